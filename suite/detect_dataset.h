// `csrd detect` as a library call, used by the CLI and by `csrd bench`: a dataset's
// detections (boxes + 17 keypoints per view, no ids) and their id sidecar, from the
// simulated detector model, a real pretrained detector run on the images (model "real"),
// or a real detector's output file (from).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/detections.h"
#include "core/split.h"

namespace csrd {

struct DetectRequest {
  std::filesystem::path dataset;
  Split split;                            // default every frame
  std::string model = "movenet";          // a model name, a calibration file, or "real"
  std::vector<std::string> set;           // model parameter overrides "name=value"
  std::string set_flag = "--set";         // the flag they came from, for errors
  std::optional<uint64_t> seed;           // simulated: default the dataset's seed
  std::filesystem::path from;             // ingest this real detector's output instead
  double min_iou = 0.5;                   // from: least box IoU of a detection matched to a subject
  std::string real_detector = "topdown";  // model "real": topdown or multipose
  int real_workers = 0;                   // 0: one per core
  std::filesystem::path real_cache;       // empty: the default cache folder
};

struct DetectResult {
  DetectionSet detections;
  DetectionIdSet ids;
  int images = 0, detection_count = 0;
  std::string summary;  // multi-line statistics (recall, misses, keypoint errors)
  std::string what;     // one line: which detector, seed or source
};

// Everything is read and checked before a detector runs; InputErrors name the flag.
DetectResult detect_dataset(const DetectRequest& request);

}  // namespace csrd
