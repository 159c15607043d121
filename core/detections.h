// Detections (docs/detections.md): what a person/pose detector found in each view of a frame,
// without subject ids, plus the id sidecar (`detections_gt`) that only the metrics read.
//
// Files: one JSON Lines file (one frame object per line, e.g. detections.jsonl) or a
// folder of per-frame files <frame:06d>.json. The sidecar has the same two layouts
// (detections_gt.jsonl or a folder) with one object per frame:
//   {"frame": 12, "views": [{"view": 1, "ids": [5, null, 3]}]}
// where ids[i] is the ground-truth subject id of detection i of that view, or null for
// a false detection.
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/coco.h"
#include "core/json_io.h"

namespace csrd {

// Most detections one view may hold (real detectors keep ~100 per image; a crowded csrd
// frame has under 60 people per view): a larger file is refused before it is expanded.
constexpr size_t kMaxDetectionsPerView = 1000;

struct DetectedKeypoint {
  double u = 0.0, v = 0.0;  // pixels
  double conf = 0.0;        // [0, 1]; 0 = not detected
};

struct Detection {
  std::array<double, 5> bbox{};  // x1, y1, x2, y2 (pixels), score in [0, 1]
  std::array<DetectedKeypoint, kNumCocoJoints> keypoints{};
};

struct ViewDetections {
  int view = 1;
  std::vector<Detection> detections;
};

struct FrameDetections {
  int frame = 0;
  std::vector<ViewDetections> views;
  const ViewDetections* find_view(int view) const;
};

struct DetectionSet {
  std::map<int, FrameDetections> frames;  // by frame number
  const FrameDetections* find_frame(int frame) const;
};

Json to_json(const FrameDetections& frame);
// Validates while reading (finite numbers, x1 <= x2, scores in [0, 1], 17 keypoints,
// views unique and >= 1); errors name `file` and the JSON path.
FrameDetections frame_detections_from_json(const Json& json, const std::string& file);
// A .jsonl file or a folder of <frame>.json files; a frame listed twice is an error.
DetectionSet read_detections(const std::filesystem::path& path);
void write_detections_jsonl(const std::filesystem::path& path, const DetectionSet& set);

// The sidecar: subject id per (view, detection index); 0 = no ground-truth subject.
struct FrameDetectionIds {
  int frame = 0;
  std::map<int, std::vector<int>> ids_by_view;
  // 0 when the view or index is unknown or the detection is a false one.
  int id_of(int view, int index) const;
};

struct DetectionIdSet {
  std::map<int, FrameDetectionIds> frames;
  const FrameDetectionIds* find_frame(int frame) const;
};

Json to_json(const FrameDetectionIds& frame);
FrameDetectionIds frame_detection_ids_from_json(const Json& json, const std::string& file);
DetectionIdSet read_detection_ids(const std::filesystem::path& path);
void write_detection_ids_jsonl(const std::filesystem::path& path, const DetectionIdSet& set);

// Where the sidecar of a detections path lives by default: detections.jsonl ->
// detections_gt.jsonl beside it; a folder dets/ -> dets_gt/ beside it.
std::filesystem::path default_detection_ids_path(const std::filesystem::path& detections);

// Checks that the sidecar covers exactly the detections (same frames, views and counts).
void check_detection_ids_cover(const DetectionSet& detections, const DetectionIdSet& ids,
                               const std::string& ids_file);

}  // namespace csrd
