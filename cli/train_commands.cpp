// csrd train (LocoNet supervised pre-training) and csrd tune (registration thresholds
// and the self-supervised appearance weights, on the train split). Training and tuning
// are the only places the pipeline reads ground truth (annotations, id sidecar).
#include <chrono>
#include <iomanip>
#include <iostream>
#include <memory>

#include "cli/command_registry.h"
#include "core/dataset_manifest.h"
#include "core/detections.h"
#include "core/error.h"
#include "core/geometry.h"
#include "pipeline/loconet.h"
#include "pipeline/pipeline.h"
#include "pipeline/self_supervision.h"
#include "pipeline/training_data.h"
#include "pipeline/tuning.h"

namespace csrd::cli {
namespace {

struct TrainArgs {
  std::vector<std::string> datasets, detections;
  std::string out, split = "train";
  int epochs = 60, hidden = 512, batch = 256, val_every = 10;
  double lr = 1e-3;
  uint64_t seed = 1;
  std::string frame = "ray";
  bool mirror = true;
};

void add_train(CLI::App& app) {
  auto a = std::make_shared<TrainArgs>();
  CLI::App* cmd = app.add_subcommand("train", "Train LocoNet on a dataset's train split");
  cmd->add_option("--dataset", a->datasets, "Dataset folder (repeatable, paired with --detections)")
      ->required();
  cmd->add_option("--detections", a->detections, "Detections of that dataset (sidecar beside)")
      ->required();
  cmd->add_option("--out", a->out, "Weight file (default assets/models/loconet_<preset>.bin)");
  cmd->add_option("--epochs", a->epochs, "Epochs")->capture_default_str();
  cmd->add_option("--hidden", a->hidden, "Hidden width")->capture_default_str();
  cmd->add_option("--batch", a->batch, "Batch size")->capture_default_str();
  cmd->add_option("--lr", a->lr, "Initial learning rate (cosine decay)")->capture_default_str();
  cmd->add_option("--seed", a->seed, "Seed (init, shuffles, dropout)")->capture_default_str();
  cmd->add_option("--split", a->split, "Split to train on")->capture_default_str();
  cmd->add_option("--frame", a->frame,
                  "Output frame: ray (distance and yaw relative to the pixel's ray) or ego")
      ->check(CLI::IsMember({"ray", "ego"}))
      ->capture_default_str();
  cmd->add_flag("--mirror,!--no-mirror", a->mirror,
                "Add every sample's mirror image (left-right flip)")
      ->capture_default_str();
  cmd->add_option("--val-every", a->val_every,
                  "Hold out frames with frame % N == 0 for the report (0 = none)")
      ->capture_default_str();
  cmd->callback([a] {
    if (a->datasets.size() != a->detections.size())
      throw InputError("command line", "--detections", "one --detections per --dataset");
    std::vector<LocoNetSample> train, val;
    std::string preset;
    Json sources = Json::array();
    for (size_t d = 0; d < a->datasets.size(); ++d) {
      const DatasetManifest manifest = read_dataset_manifest(a->datasets[d]);
      if (preset.empty()) preset = manifest.preset;
      const DetectionSet dets = read_detections(a->detections[d]);
      const DetectionIdSet ids = read_detection_ids(default_detection_ids_path(a->detections[d]));
      for (auto& t : loconet_training_samples(a->datasets[d], manifest, dets, ids, a->split))
        (a->val_every > 0 && t.frame % a->val_every == 0 ? val : train).push_back(t.sample);
      sources.push_back({{"dataset", manifest.dataset_id}, {"detections", a->detections[d]}});
    }
    if (train.size() < 2) throw InputError("command line", "--dataset", "no training samples");
    LocoNetTrainOptions o;
    o.net.hidden = a->hidden;
    o.epochs = a->epochs;
    o.batch = a->batch;
    o.lr = a->lr;
    o.seed = a->seed;
    o.frame = a->frame == "ego" ? LocoNetFrame::kEgo : LocoNetFrame::kRay;
    o.mirror = a->mirror;
    std::cerr << "csrd train: " << train.size() << " samples, " << val.size() << " held out\n";
    const auto t0 = std::chrono::steady_clock::now();
    LocoNet net = train_loconet(train, o, [&](int epoch, double loss) {
      if (epoch % 10 == 9 || epoch == o.epochs - 1)
        std::cerr << "  epoch " << epoch + 1 << " loss " << loss << "\n";
    });
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const LocoNetEval ev = evaluate_loconet(net, val.empty() ? train : val);
    Json info;
    info["sources"] = sources;
    info["split"] = a->split;
    info["samples"] = train.size();
    info["epochs"] = o.epochs;
    info["batch"] = o.batch;
    info["lr"] = o.lr;
    info["seed"] = o.seed;
    info["frame"] = a->frame;
    info["mirror"] = o.mirror;
    info["train_seconds"] = round_to(secs, 0.1);
    Json held;
    held["count"] = ev.count;
    held["pos_mean_m"] = round_to(ev.pos_mean_m, 1e-4);
    held["pos_median_m"] = round_to(ev.pos_median_m, 1e-4);
    held["yaw_mean_deg"] = round_to(ev.yaw_mean_deg, 1e-3);
    held["yaw_median_deg"] = round_to(ev.yaw_median_deg, 1e-3);
    info["heldout"] = held;
    net.info() = info;
    const std::filesystem::path out = a->out.empty()
                                          ? default_loconet_path(preset.empty() ? "csrd2" : preset)
                                          : std::filesystem::path(a->out);
    net.save(out);
    std::cout << std::fixed << std::setprecision(3) << "held-out (" << ev.count << "): pos mean "
              << ev.pos_mean_m << " m, median " << ev.pos_median_m << " m; yaw mean "
              << ev.yaw_mean_deg << " deg, median " << ev.yaw_median_deg << " deg; " << secs
              << " s -> " << out.string() << "\n";
  });
}

struct TuneArgs {
  std::string dataset, detections, loconet, out;
  bool selfsup = true;
};

void add_tune(CLI::App& app) {
  auto a = std::make_shared<TuneArgs>();
  CLI::App* cmd =
      app.add_subcommand("tune",
                         "Choose registration thresholds and train the self-supervised appearance "
                         "weights on the train split");
  cmd->add_option("--dataset", a->dataset, "Dataset folder")->required();
  cmd->add_option("--detections", a->detections, "Detections (sidecar beside)")->required();
  cmd->add_option("--loconet", a->loconet, "LocoNet weights (default: the preset's)");
  cmd->add_option("--out", a->out, "Output (default assets/models/registration_<preset>.json)");
  cmd->add_flag("--selfsup,!--no-selfsup", a->selfsup, "Train the self-supervised weights");
  cmd->callback([a] {
    const DatasetManifest manifest = read_dataset_manifest(a->dataset);
    const std::string preset = manifest.preset.empty() ? "csrd2" : manifest.preset;
    const LocoNet loconet = LocoNet::load(a->loconet.empty() ? default_loconet_path(preset)
                                                             : std::filesystem::path(a->loconet));
    const DetectionSet dets = read_detections(a->detections);
    // Ground truth for scoring only: the methods below never see it.
    const DetectionIdSet ids = read_detection_ids(default_detection_ids_path(a->detections));
    const auto frames = frame_inputs(a->dataset, manifest, dets, "train", true);
    if (frames.empty()) throw InputError(a->dataset, "split", "no train frames with detections");
    std::vector<std::vector<ViewFeatures>> features;
    for (const auto& f : frames) features.push_back(extract_features(f, loconet));
    auto score = [&](const MethodSpec& m, const VecX& w, std::vector<FrameRegistration>* regs) {
      Predictions p;
      for (size_t f = 0; f < frames.size(); ++f) {
        const auto obs = make_observation(frames[f].frame, features[f], m.appearance, w, nullptr);
        FrameRegistration r = register_frame(obs, m.params);
        p.frames.push_back(to_frame_prediction(frames[f].frame, features[f], r));
        if (regs) regs->push_back(std::move(r));
      }
      return association_score(p, ids).f1;
    };
    TunedParams tuned;
    auto grid = [&](AppearanceMode mode, const VecX& w) {
      double best = -1;
      TunedParams out = tuned;
      for (double angle : {30.0, 60.0, 90.0, 180.0})
        for (int k = 0; k <= 19; ++k) {
          TunedParams t = tuned;
          t.min_similarity = 0.05 * k;
          t.max_angle_deg = angle;
          MethodSpec m = method_spec("bevsee-noselfsup", t);
          m.appearance = mode;
          const double f1 = score(m, w, nullptr);
          if (f1 > best + 1e-12)
            best = f1, out.min_similarity = t.min_similarity, out.max_angle_deg = angle;
        }
      std::cerr << "  best train F1 " << best << " at min_similarity " << out.min_similarity
                << ", max_angle " << out.max_angle_deg << "\n";
      return std::make_pair(out, best);
    };
    std::cerr << "csrd tune: " << frames.size() << " train frames; histogram similarity\n";
    auto [base, base_f1] = grid(AppearanceMode::kHistogram, VecX());
    tuned = base;
    Json prov;
    prov["dataset"] = manifest.dataset_id;
    prov["detections"] = a->detections;
    prov["split"] = "train";
    prov["criterion"] = "association F1 (mean over frames), grid over min_similarity x max_angle";
    prov["histogram_train_f1"] = base_f1;
    if (a->selfsup) {
      std::vector<FrameRegistration> regs;
      score(method_spec("bevsee-noselfsup", tuned), VecX(), &regs);
      std::vector<SelfSupervisionFrame> ss;
      for (size_t f = 0; f < frames.size(); ++f) ss.push_back({features[f], regs[f]});
      double loss = 0;
      const VecX w = train_selfsup_weights(ss, {}, &loss);
      std::cerr << "  self-supervised weights: pseudo-similarity L2 loss " << loss << "\n";
      auto [ssp, ss_f1] = grid(AppearanceMode::kSelfSupervised, w);
      tuned.selfsup_min_similarity = ssp.min_similarity;
      tuned.selfsup_max_angle_deg = ssp.max_angle_deg;
      tuned.selfsup_weights = w;
      prov["selfsup_train_f1"] = ss_f1;
      prov["selfsup_loss"] = loss;
    }
    const std::filesystem::path out =
        a->out.empty() ? default_tuned_params_path(preset) : std::filesystem::path(a->out);
    write_tuned_params(out, tuned, prov);
    std::cout << "wrote " << out.string() << "\n";
  });
}

const RegisterCommands kTrain(add_train);
const RegisterCommands kTune(add_tune);

}  // namespace
}  // namespace csrd::cli
