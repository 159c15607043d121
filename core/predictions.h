// The submission format (eval/README.md): what any registration method writes and
// `csrd eval` scores. Everything is in the ego BEV frame of each frame's reference view
// (x forward, y left, yaw counter-clockwise in degrees); the reference camera is at the
// origin with yaw 0 and is not listed.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/json_io.h"

namespace csrd {

struct DetectionSet;
struct DatasetManifest;

struct PredictedCamera {
  int view = 0;
  double x = 0.0, y = 0.0;  // meters
  double yaw_deg = 0.0;
};

struct DetectionRef {
  int view = 0;
  int index = 0;  // into that view's detections of the frame
  bool operator==(const DetectionRef& o) const { return view == o.view && index == o.index; }
  bool operator<(const DetectionRef& o) const {
    return view != o.view ? view < o.view : index < o.index;
  }
};

struct PredictedSubject {
  double x = 0.0, y = 0.0;  // meters
  double yaw_deg = 0.0;
  // The detections the subject was built from; the first is its representative.
  std::vector<DetectionRef> detections;
};

struct FramePrediction {
  int frame = 0;
  int reference_view = 1;
  std::vector<PredictedCamera> cameras;
  std::vector<PredictedSubject> subjects;
  const PredictedCamera* find_camera(int view) const;
};

struct Predictions {
  std::string method;
  std::string dataset;  // dataset id of dataset.json
  std::vector<FramePrediction> frames;
  const FramePrediction* find_frame(int frame) const;
};

// Yaw values must lie in [-360, 360] (any wrap convention is accepted inside it).
constexpr double kMaxAbsYawDeg = 360.0;
// Positions must lie within 100 km of the ego camera: farther is a unit or sign bug, and
// squaring 1e308 m would overflow the error statistics to infinity.
constexpr double kMaxAbsCoordinateM = 1e5;

Json to_json(const Predictions& predictions);
// Structural checks: required fields, types, finite numbers, yaw range, frames and
// camera views unique. Errors name the file, the frame and the JSON path.
Predictions predictions_from_json(const Json& json, const std::string& file);
// Reads a file; NaN / Infinity literals (not JSON, but written by some tools) get a
// clear error instead of a parser message.
Predictions read_predictions(const std::filesystem::path& path);
// The same from the file's text (`file` names it in errors).
Predictions parse_predictions_text(const std::string& text, const std::string& file);
void write_predictions(const std::filesystem::path& path, const Predictions& predictions);

// Checks a submission against the dataset and detections it claims to be for: dataset
// id, frames known, views known (and not the reference view), detection references
// valid, no detection used twice, plus the structural checks above (so an in-memory
// submission gets them too). Throws InputError(file, "frame F: /frames/i/...", ...).
void validate_predictions(const Predictions& predictions, const DatasetManifest& manifest,
                          const std::map<int, std::vector<int>>& views_by_frame,
                          const DetectionSet& detections, const std::string& file);

}  // namespace csrd
