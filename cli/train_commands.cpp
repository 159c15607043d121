// csrd train (LocoNet supervised pre-training) and csrd tune (registration thresholds
// and the self-supervised appearance weights, on the train split): flags over
// train_loconet_on_datasets (pipeline/loconet_training.h) and tune_dataset
// (pipeline/tune_dataset.h). Training and tuning are the only places the pipeline reads
// ground truth (annotations, id sidecar).
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli/command_registry.h"
#include "core/dataset_manifest.h"
#include "core/error.h"
#include "core/output_paths.h"
#include "generator/scene_config.h"
#include "pipeline/loconet.h"
#include "pipeline/loconet_training.h"
#include "pipeline/pipeline.h"
#include "pipeline/reid_network.h"
#include "pipeline/tune_dataset.h"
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
  std::string keypoint_input = "mask";
  bool mirror = true;
  std::string init;  // start from these weights instead of pre-training
  int camera_epochs = 0;
  double camera_lr = 1e-4, camera_yaw_weight = 1.0, camera_supervised_weight = 0.0;
  int camera_batch = 128;
  bool evaluate_only = false;
};

// Numeric options a training run cannot use (NaN, <= 0) fail on the command line, before
// any data is read.
CLI::Validator finite_in(double lo, double hi, bool lo_open) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        double v = 0;
        try {
          size_t used = 0;
          v = std::stod(text, &used);
          if (used != text.size()) return "expected a number, got '" + text + "'";
        } catch (const std::exception&) {
          return "expected a number, got '" + text + "'";
        }
        if (!std::isfinite(v) || (lo_open ? v <= lo : v < lo) || v > hi) {
          std::ostringstream m;
          m << "expected a finite number in " << (lo_open ? "(" : "[") << lo << ", " << hi
            << "], got " << text;
          return m.str();
        }
        return "";
      },
      "FINITE");
}

void add_train(CLI::App& app) {
  auto a = std::make_shared<TrainArgs>();
  CLI::App* cmd = app.add_subcommand("train", "Train LocoNet on a dataset's train split");
  cmd->add_option("--dataset", a->datasets, "Dataset folder (repeatable, paired with --detections)")
      ->required();
  cmd->add_option("--detections", a->detections, "Detections of that dataset (sidecar beside)")
      ->required();
  cmd->add_option("--out", a->out, "Weight file (default assets/models/loconet_<preset>.bin)");
  cmd->add_option("--epochs", a->epochs, "Epochs")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--hidden", a->hidden, "Hidden width")
      ->check(CLI::Range(1, kMaxMlpHidden))
      ->capture_default_str();
  cmd->add_option("--batch", a->batch, "Batch size")
      ->check(CLI::Range(1, 1 << 20))
      ->capture_default_str();
  cmd->add_option("--lr", a->lr, "Initial learning rate (cosine decay)")
      ->check(finite_in(0, 10, true))
      ->capture_default_str();
  cmd->add_option("--seed", a->seed, "Seed (init, shuffles, dropout)")->capture_default_str();
  cmd->add_option("--split", a->split, "Split to train on")->capture_default_str();
  cmd->add_option("--frame", a->frame,
                  "Output frame: ray (distance and yaw relative to the pixel's ray) or ego")
      ->check(CLI::IsMember({"ray", "ego"}))
      ->capture_default_str();
  cmd->add_option("--keypoint-input", a->keypoint_input,
                  "What LocoNet reads beside each joint's position: a 0/1 mask of the detected "
                  "joints, or their confidences (pipeline/README.md, LocoNet)")
      ->check(CLI::IsMember({"confidence", "mask"}))
      ->capture_default_str();
  cmd->add_flag("--mirror,!--no-mirror", a->mirror,
                "Add every sample's mirror image (left-right flip)")
      ->capture_default_str();
  cmd->add_option("--val-every", a->val_every,
                  "Hold out frames with frame % N == 0 for the report (0 = none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--init", a->init, "Start from these weights (skips the supervised pre-training)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--camera-loss-epochs", a->camera_epochs,
                  "Then fine-tune with the paper's camera loss (Eq. 4) for N epochs over the "
                  "same-subject cross-view pairs (0 = off)")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  cmd->add_option("--camera-loss-lr", a->camera_lr, "Fine-tuning learning rate (cosine decay)")
      ->check(finite_in(0, 10, true))
      ->capture_default_str();
  cmd->add_option("--camera-loss-batch", a->camera_batch, "Fine-tuning batch, in pairs")
      ->check(CLI::Range(1, 1 << 20))
      ->capture_default_str();
  cmd->add_option("--camera-yaw-weight", a->camera_yaw_weight,
                  "Weight of the camera loss's yaw term (0 = the paper's 'w/o GT δθ')")
      ->check(finite_in(0, 1000, false))
      ->capture_default_str();
  cmd->add_option("--camera-supervised-weight", a->camera_supervised_weight,
                  "Weight of the per-subject pre-training loss kept during fine-tuning")
      ->check(finite_in(0, 1000, false))
      ->capture_default_str();
  cmd->add_flag("--evaluate-only", a->evaluate_only,
                "With --init: print the weights' held-out errors (all samples when "
                "--val-every 0) and write nothing");
  cmd->callback([a] {
    if (a->datasets.size() != a->detections.size())
      throw InputError("command line", "--detections", "one --detections per --dataset");
    LocoNetTrainRequest req;
    {
      std::vector<InputPath> inputs = {{a->init, "--init", InputKind::kFile}};
      for (size_t d = 0; d < a->datasets.size(); ++d) {
        inputs.push_back({a->datasets[d], "--dataset", InputKind::kDataset});
        inputs.push_back({a->detections[d], "--detections", InputKind::kFile});
        req.sources.push_back({a->datasets[d], a->detections[d]});
      }
      check_outputs_avoid_inputs({{a->out, "--out"}}, inputs);
    }
    req.split = a->split;
    req.val_every = a->val_every;
    req.train.net.hidden = a->hidden;
    req.train.epochs = a->epochs;
    req.train.batch = a->batch;
    req.train.lr = a->lr;
    req.train.seed = a->seed;
    req.train.frame = a->frame == "ego" ? LocoNetFrame::kEgo : LocoNetFrame::kRay;
    req.train.mirror = a->mirror;
    req.train.keypoint_input =
        a->keypoint_input == "confidence" ? KeypointInput::kConfidence : KeypointInput::kMask;
    req.init = a->init;
    req.evaluate_only = a->evaluate_only;
    req.camera_finetune = a->camera_epochs > 0;
    req.camera.epochs = a->camera_epochs;
    req.camera.batch_pairs = a->camera_batch;
    req.camera.lr = a->camera_lr;
    req.camera.yaw_weight = a->camera_yaw_weight;
    req.camera.supervised_weight = a->camera_supervised_weight;
    req.camera.mirror = a->mirror;
    req.camera.seed = a->seed;
    LocoNetTrainProgress progress;
    progress.samples = [](size_t train, size_t val, size_t pairs, size_t val_pairs) {
      std::cerr << "csrd train: " << train << " samples, " << val << " held out; " << pairs
                << " cross-view pairs, " << val_pairs << " held out\n";
    };
    progress.epoch = [](const std::string& stage, int epoch, int epochs, double loss) {
      if (stage == "camera-loss")
        std::cerr << "  camera-loss epoch " << epoch + 1 << " loss " << loss << "\n";
      else if (epoch % 10 == 9 || epoch == epochs - 1)
        std::cerr << "  epoch " << epoch + 1 << " loss " << loss << "\n";
    };
    progress.evaluated = [](const std::string& stage, const LocoNetHeldout& h) {
      const LocoNetEval& ev = h.samples;
      const CameraPairEval& pe = h.pairs;
      std::cout << std::fixed << std::setprecision(3) << stage << " held-out (" << ev.count
                << "): pos mean " << ev.pos_mean_m << " m, median " << ev.pos_median_m
                << " m; yaw mean " << ev.yaw_mean_deg << " deg, median " << ev.yaw_median_deg
                << " deg; single-pair camera (" << pe.count << "): pos mean " << pe.pos_mean_m
                << " m, median " << pe.pos_median_m << " m; yaw mean " << pe.yaw_mean_deg
                << " deg, median " << pe.yaw_median_deg << " deg\n";
      for (const LocoNetRayErrorBand& b : ev.ray_bands) {
        std::cout << "  distance " << b.min_distance_m << "-";
        if (b.max_distance_m > 0) std::cout << b.max_distance_m;
        std::cout << " m (" << b.count << "): along the ray sigma " << b.along_sigma_m
                  << " m (mean " << b.along_mean_m << "), across sigma " << b.cross_sigma_m
                  << " m (mean " << b.cross_mean_m << "); yaw mean " << b.yaw_mean_deg
                  << " deg, median " << b.yaw_median_deg << " deg\n";
      }
    };
    const LocoNetTrainResult r = train_loconet_on_datasets(req, progress);
    if (!r.trained) return;
    const std::filesystem::path out =
        a->out.empty() ? default_loconet_path(r.preset.empty() ? "csrd2" : r.preset)
                       : std::filesystem::path(a->out);
    r.net.save(out);
    std::cout << "-> " << out.string() << "\n";
  });
}

struct TuneArgs : TuneRequest {
  std::string out;
};

void add_tune(CLI::App& app) {
  auto a = std::make_shared<TuneArgs>();
  CLI::App* cmd =
      app.add_subcommand("tune",
                         "Choose registration thresholds, train the self-supervised appearance "
                         "weights and fit the re-id metric on the train split");
  cmd->add_option("--dataset", a->dataset, "Dataset folder")->required();
  cmd->add_option("--detections", a->detections, "Detections (sidecar beside)")->required();
  cmd->add_option("--loconet", a->loconet, "LocoNet weights (default: the preset's)");
  cmd->add_option("--out", a->out, "Output (default assets/models/registration_<preset>.json)");
  cmd->add_flag("--selfsup,!--no-selfsup", a->selfsup, "Train the self-supervised weights");
  cmd->add_flag("--reid,!--no-reid", a->reid,
                "Fit the re-id metric (supervised by the train split's id sidecar)");
  cmd->add_flag("--cnn,!--no-cnn", a->cnn,
                "Set the re-id network's gates and train its self-supervised weights");
  cmd->add_option("--cnn-network", a->cnn_network,
                  "The re-id network (default assets/models/reid_<preset>.onnx; it must lie "
                  "beside --out, which names it)");
  cmd->add_option("--facing-network", a->facing_network,
                  "The facing network the parameters name for the -facing methods (default "
                  "assets/models/facing_<preset>.onnx when it lies beside --out)");
  cmd->add_option("--from", a->from,
                  "Start from this parameters file (keeping what it holds) instead of the "
                  "histogram gate search; with --no-selfsup --no-reid only the network's part "
                  "is redone");
  cmd->add_option("--multiview-dataset", a->multiview_dataset,
                  "With --reid: a dataset of more than two views, generated with a seed other "
                  "than its preset's (never the test data), to choose csrd-reid's multi-view "
                  "matching gate on");
  cmd->add_option("--multiview-detections", a->multiview_detections,
                  "Its detections (sidecar beside; default <dataset>/detections.jsonl)");
  cmd->add_option("--heldout-dataset", a->heldout_dataset,
                  "With --reid: a dataset whose people the metric never saw, to report its "
                  "re-id rank-1 on (never to choose anything); default: --dataset's test-split "
                  "frames, if it has any with detections");
  cmd->add_option("--heldout-detections", a->heldout_detections,
                  "Its detections (sidecar beside; default <dataset>/detections.jsonl)");
  cmd->callback([a] {
    // --from may be --out: it is read whole before anything is written.
    check_outputs_avoid_inputs(
        {{a->out, "--out"}}, {{a->dataset, "--dataset", InputKind::kDataset},
                              {a->cnn_network, "--cnn-network", InputKind::kFile},
                              {a->facing_network, "--facing-network", InputKind::kFile},
                              {a->detections, "--detections", InputKind::kFile},
                              {a->loconet, "--loconet", InputKind::kFile},
                              {a->multiview_dataset, "--multiview-dataset", InputKind::kDataset},
                              {a->multiview_detections, "--multiview-detections", InputKind::kFile},
                              {a->heldout_dataset, "--heldout-dataset", InputKind::kDataset},
                              {a->heldout_detections, "--heldout-detections", InputKind::kFile}});
    const DatasetManifest manifest = read_dataset_manifest(a->dataset);
    const std::string preset = manifest.preset.empty() ? "csrd2" : manifest.preset;
    // The multi-view tuning set is checked before the long work: never the test data.
    if (!a->multiview_dataset.empty()) {
      const DatasetManifest mv = read_dataset_manifest(a->multiview_dataset);
      const SceneConfig preset_config = resolve_config({mv.preset, "", {}, {}, {}});
      if (mv.seed == preset_config.seed)
        throw InputError(a->multiview_dataset, "seed",
                         "is the " + mv.preset + " preset's own seed (" + std::to_string(mv.seed) +
                             "), i.e. its test data; generate the tuning set with another --seed");
    }
    const std::filesystem::path out =
        a->out.empty() ? default_tuned_params_path(preset) : std::filesystem::path(a->out);
    TuneRequest req = *a;
    if (a->cnn) {
      const std::filesystem::path path = a->cnn_network.empty()
                                             ? default_reid_network_path(preset)
                                             : std::filesystem::path(a->cnn_network);
      if (resolved_path(path.parent_path()) != resolved_path(out.parent_path()))
        throw InputError("command line", "--cnn-network",
                         path.string() + " must lie beside the parameters file " + out.string() +
                             ", which names it by its file name");
      req.cnn_network = path.string();
    }
    if (!a->facing_network.empty()) {
      if (resolved_path(std::filesystem::path(a->facing_network).parent_path()) !=
          resolved_path(out.parent_path()))
        throw InputError("command line", "--facing-network",
                         a->facing_network + " must lie beside the parameters file " +
                             out.string() + ", which names it by its file name");
    } else if (const auto shipped = default_facing_network_path(preset);
               std::filesystem::exists(shipped) &&
               resolved_path(shipped.parent_path()) == resolved_path(out.parent_path())) {
      req.facing_network = shipped.string();
    }
    req.log = &std::cerr;
    const TuneResult r = tune_dataset(req);
    const TunedParams& tuned = r.tuned;
    const Json& prov = r.provenance;
    write_tuned_params(out, tuned, prov);
    std::cout << "wrote " << out.string() << "\n";
  });
}

const RegisterCommands kTrain(add_train);
const RegisterCommands kTune(add_tune);

}  // namespace
}  // namespace csrd::cli
