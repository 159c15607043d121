// Scoring a submission against a dataset: load and validate everything first (so a
// malformed submission fails before any output exists), then run every metric on the
// frames of a split, with ground truth in each frame's reference-view ego frame.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/annotation.h"
#include "core/association_scoring.h"
#include "core/dataset_manifest.h"
#include "core/detections.h"
#include "core/predictions.h"
#include "core/split.h"
#include "eval/camera_metrics.h"
#include "eval/geometric_similarity.h"
#include "eval/subject_metrics.h"

namespace csrd {

enum class Protocol { kId, kMatch, kAll };
Protocol parse_protocol(const std::string& name);  // "id", "match", "all"
std::string protocol_name(Protocol p);

struct EvalPaths {
  std::filesystem::path dataset;        // folder holding dataset.json
  std::filesystem::path detections;     // .jsonl or folder
  std::filesystem::path detection_ids;  // empty: default_detection_ids_path(detections)
  std::filesystem::path predictions;    // submission .json
};

struct EvalData {
  DatasetManifest manifest;
  std::map<int, FrameAnnotation> annotations;  // frames of the split and predicted frames
  DetectionSet detections;
  DetectionIdSet ids;
  Predictions predictions;
  std::string detections_file = "detections", ids_file = "detections_gt",
              predictions_file = "predictions";
};

// Frames of `split` in the manifest.
std::vector<int> split_frames(const DatasetManifest& manifest, const Split& split);

// Reads and validates (validate_eval_data); throws InputError naming file and field.
EvalData load_eval_data(const EvalPaths& paths, const Split& split);
// Detections cover the split, the sidecar covers the detections and names subjects of
// the frame, detection views are cameras of the frame, the submission is valid.
void validate_eval_data(const EvalData& data, const Split& split);

struct EvalOptions {
  Split split = "test";
  Protocol protocol = Protocol::kAll;  // which subject protocol(s) the report shows
  double match_gate_m = kMatchGateM;
};

struct FrameResult {
  int frame = 0;
  int reference_view = 1;
  bool predicted = false;
  std::vector<CameraError> cameras;
  IdProtocolFrame id;
  MatchProtocolFrame match;
  AssociationFrame association;
  std::optional<double> geometric_similarity;
};

struct EvalResult {
  std::string dataset_id, method, split;
  Protocol protocol = Protocol::kAll;
  double match_gate_m = kMatchGateM;
  int frames_expected = 0, frames_predicted = 0, frames_outside_split = 0;
  ErrorStats cameras;
  IdSummary subjects_id;
  MatchSummary subjects_match;
  AssociationSummary association;
  GeoSimSummary geometric_similarity;
  std::vector<FrameResult> frames;  // by frame number
};

// Truth of a frame as the metrics see it (reference view of the prediction, else view 1
// or the lowest view the frame has).
EgoTruth frame_truth(const FrameAnnotation& annotation, const FramePrediction* prediction);

// Scores the frames of options.split; data must have passed validate_eval_data.
EvalResult evaluate(const EvalData& data, const EvalOptions& options);

// Summaries of a subset of frames (per-frame breakdowns use one frame).
void summarize_frames(const std::vector<FrameResult>& frames, EvalResult& into);

}  // namespace csrd
