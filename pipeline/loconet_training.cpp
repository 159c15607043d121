#include "pipeline/loconet_training.h"

#include <chrono>

#include "core/dataset_manifest.h"
#include "core/detections.h"
#include "core/error.h"
#include "core/geometry.h"
#include "pipeline/training_data.h"

namespace csrd {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

Json LocoNetHeldout::json() const {
  Json bands = Json::array();
  for (const LocoNetRayErrorBand& b : samples.ray_bands)
    bands.push_back({{"min_distance_m", b.min_distance_m},
                     {"max_distance_m", b.max_distance_m},
                     {"count", b.count},
                     {"along_sigma_m", round_to(b.along_sigma_m, 1e-4)},
                     {"cross_sigma_m", round_to(b.cross_sigma_m, 1e-4)},
                     {"yaw_mean_deg", round_to(b.yaw_mean_deg, 1e-3)},
                     {"yaw_median_deg", round_to(b.yaw_median_deg, 1e-3)}});
  Json held;
  held["count"] = samples.count;
  held["ray_bands"] = bands;
  held["pos_mean_m"] = round_to(samples.pos_mean_m, 1e-4);
  held["pos_median_m"] = round_to(samples.pos_median_m, 1e-4);
  held["yaw_mean_deg"] = round_to(samples.yaw_mean_deg, 1e-3);
  held["yaw_median_deg"] = round_to(samples.yaw_median_deg, 1e-3);
  held["pair_count"] = pairs.count;
  held["pair_pos_mean_m"] = round_to(pairs.pos_mean_m, 1e-4);
  held["pair_pos_median_m"] = round_to(pairs.pos_median_m, 1e-4);
  held["pair_yaw_mean_deg"] = round_to(pairs.yaw_mean_deg, 1e-3);
  held["pair_yaw_median_deg"] = round_to(pairs.yaw_median_deg, 1e-3);
  return held;
}

LocoNetTrainResult train_loconet_on_datasets(const LocoNetTrainRequest& req,
                                             const LocoNetTrainProgress& progress) {
  if (req.evaluate_only && req.init.empty())
    throw InputError("command line", "--evaluate-only", "needs --init WEIGHTS");
  if (req.sources.empty()) throw InputError("command line", "--dataset", "no dataset given");
  std::vector<LocoNetSample> train, val;
  std::vector<CameraLossPair> train_pairs, val_pairs;  // same-subject cross-view pairs
  LocoNetTrainResult result;
  // Weights to start from fix the encoding of the samples.
  if (!req.init.empty()) result.net = LocoNet::load(req.init);
  const KeypointInput input =
      req.init.empty() ? req.train.keypoint_input : result.net.keypoint_input();
  Json sources = Json::array();
  for (const LocoNetTrainSource& source : req.sources) {
    const DatasetManifest manifest = read_dataset_manifest(source.dataset);
    if (result.preset.empty()) result.preset = manifest.preset;
    const DetectionSet dets = read_detections(source.detections);
    const DetectionIdSet ids = read_detection_ids(default_detection_ids_path(source.detections));
    std::vector<TrainingSample> dataset_train, dataset_val;
    for (auto& t : loconet_training_samples(source.dataset, manifest, dets, ids, req.split, input))
      (req.val_every > 0 && t.frame % req.val_every == 0 ? dataset_val : dataset_train)
          .push_back(std::move(t));
    // Pairs index into the concatenated sample lists.
    auto append = [](const std::vector<TrainingSample>& from, std::vector<LocoNetSample>& to,
                     std::vector<CameraLossPair>& to_pairs) {
      const int offset = static_cast<int>(to.size());
      for (const CameraLossPair& p : camera_loss_pairs(from))
        to_pairs.push_back({p.ref + offset, p.unr + offset});
      for (const TrainingSample& t : from) to.push_back(t.sample);
    };
    append(dataset_train, train, train_pairs);
    append(dataset_val, val, val_pairs);
    sources.push_back(
        {{"dataset", manifest.dataset_id}, {"detections", source.detections.string()}});
  }
  if (train.size() < 2) throw InputError("command line", "--dataset", "no training samples");
  if (progress.samples)
    progress.samples(train.size(), val.size(), train_pairs.size(), val_pairs.size());
  const std::vector<LocoNetSample>& report = val.empty() ? train : val;
  const std::vector<CameraLossPair>& report_pairs = val.empty() ? train_pairs : val_pairs;
  const auto evaluate = [&](const std::string& stage, const LocoNet& net) {
    LocoNetHeldout h{evaluate_loconet(net, report),
                     evaluate_camera_pairs(net, report, report_pairs)};
    if (progress.evaluated) progress.evaluated(stage, h);
    return h.json();
  };
  const LocoNetTrainOptions& o = req.train;
  const std::string frame_name = o.frame == LocoNetFrame::kEgo ? "ego" : "ray";
  Json info;
  if (req.init.empty()) {
    const auto t0 = std::chrono::steady_clock::now();
    result.net = train_loconet(train, o, [&](int epoch, double loss) {
      if (progress.epoch) progress.epoch("pre-training", epoch, o.epochs, loss);
    });
    info["sources"] = sources;
    info["split"] = req.split.name();
    info["samples"] = train.size();
    info["epochs"] = o.epochs;
    info["batch"] = o.batch;
    info["lr"] = o.lr;
    info["seed"] = o.seed;
    info["frame"] = frame_name;
    info["mirror"] = o.mirror;
    info["keypoint_input"] = input == KeypointInput::kMask ? "mask" : "confidence";
    info["train_seconds"] = round_to(seconds_since(t0), 0.1);
    info["heldout"] = evaluate("pre-trained", result.net);
  } else {
    info = result.net.info_const();  // the pre-training's provenance, kept
    evaluate("initial", result.net);
    if (req.evaluate_only) return result;
  }
  if (req.camera_finetune) {
    if (train_pairs.size() < 2)
      throw InputError("command line", "--camera-loss-epochs",
                       "the train frames have fewer than 2 same-subject cross-view pairs");
    const CameraLossOptions& c = req.camera;
    const auto t0 = std::chrono::steady_clock::now();
    result.net = finetune_loconet_camera_loss(
        result.net, train, train_pairs, c, [&](int epoch, double loss) {
          if (progress.epoch) progress.epoch("camera-loss", epoch, c.epochs, loss);
        });
    Json ft;
    ft["sources"] = sources;
    ft["split"] = req.split.name();
    ft["pairs"] = train_pairs.size();
    ft["epochs"] = c.epochs;
    ft["batch_pairs"] = c.batch_pairs;
    ft["lr"] = c.lr;
    ft["yaw_weight"] = c.yaw_weight;
    ft["supervised_weight"] = c.supervised_weight;
    ft["mirror"] = c.mirror;
    ft["seed"] = c.seed;
    ft["train_seconds"] = round_to(seconds_since(t0), 0.1);
    ft["heldout"] = evaluate("camera-loss", result.net);
    info["camera_loss_finetune"] = ft;
  } else if (!req.init.empty()) {
    throw InputError("command line", "--init", "nothing to do: give --camera-loss-epochs N");
  }
  result.net.info() = info;
  result.trained = true;
  return result;
}

}  // namespace csrd
