#include "suite/detect_dataset.h"

#include "core/dataset_files.h"
#include "core/dataset_manifest.h"
#include "core/error.h"
#include "detectors/real_detector.h"
#include "generator/detections_import.h"
#include "generator/detector_model.h"

namespace csrd {

DetectResult detect_dataset(const DetectRequest& req) {
  const DatasetManifest manifest = read_dataset_manifest(req.dataset);
  const std::vector<FrameAnnotation> frames = read_dataset_frames(req.dataset, manifest, req.split);
  const bool real = is_real_detector_model(req.model);
  DetectResult out;
  DetectionStats stats;
  if (!req.from.empty() || real) {
    if (real && !req.set.empty())
      throw InputError("command line", req.set_flag, "the real detector has no model parameters");
    std::filesystem::path from = req.from;
    if (real) {
      RealDetectorOptions options;
      options.detector = req.real_detector;
      options.workers = req.real_workers;
      options.cache_dir = req.real_cache;
      std::vector<int> frame_numbers;
      for (const FrameAnnotation& f : frames) frame_numbers.push_back(f.frame);
      from = run_real_detector(req.dataset, manifest, frame_numbers, options);
    }
    ImportResult r = import_detections(from, frames, req.min_iou);
    out.detections = std::move(r.detections);
    out.ids = std::move(r.ids);
    stats = r.stats;
    out.what = real ? "real detector " + req.real_detector + " (outputs " +
                          from.parent_path().string() + ")"
                    : "imported " + std::to_string(r.images) + " images from " + req.from.string();
  } else {
    DetectorParams params = detector_params_for_model(req.model, "command line");
    for (const auto& s : req.set) set_detector_param(params, s, req.set_flag);
    validate_detector_params(params, req.set_flag);
    const uint64_t seed = req.seed.value_or(manifest.seed);
    DatasetDetections r = simulate_dataset_detections(frames, params, seed);
    out.detections = std::move(r.detections);
    out.ids = std::move(r.ids);
    stats = r.stats;
    out.what = "model " + req.model + ", seed " + std::to_string(seed);
  }
  out.images = stats.images;
  out.detection_count = stats.detections;
  out.summary = stats.summary();
  return out;
}

}  // namespace csrd
