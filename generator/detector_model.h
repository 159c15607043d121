// The simulated person/pose detector of `csrd detect` (docs/detections.md): turns the
// ground-truth annotations of a frame into detections like a bottom-up pose detector
// (OpenPifPaf) would produce them — per-joint pixel noise scaled by person size,
// dropped or low-confidence occluded joints, missed small/occluded people, boxes from
// the noisy keypoints, rare false positives — plus the id sidecar. Every parameter is
// a documented field of DetectorParams; docs/detections.md explains each default.
//
// Determinism: the detections of (frame f, view k) come from
// Rng::stream({seed, kDetectStream, f, k, ...}) only, so a frame's detections do not
// depend on which other frames are processed.
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/annotation.h"
#include "core/dataset_manifest.h"
#include "core/detections.h"
#include "core/split.h"
#include "core/json_io.h"

    namespace csrd {

  struct DetectorParams {
    std::string model = "pifpaf";  // preset the values came from

    // Keypoint noise: sigma_px = max(sigma_min_px, sigma_height_frac * person height in
    // pixels) * the joint group's scale (occluded joints: * occluded_sigma_scale).
    double sigma_height_frac = 0.015;
    double sigma_min_px = 0.7;
    double sigma_scale_face = 0.8;      // nose, eyes, ears
    double sigma_scale_shoulder = 1.0;  // shoulders
    double sigma_scale_hip = 1.3;       // hips (the joint is inside the body, hard to place)
    double sigma_scale_elbow_knee = 1.2;
    double sigma_scale_wrist_ankle = 1.6;
    double occluded_sigma_scale = 2.0;
    // Heavy tail: with this probability a joint lands outlier_sigma_scale times farther.
    double outlier_prob = 0.02;
    double outlier_sigma_scale = 5.0;
    double left_right_swap_prob = 0.02;  // whole-body left/right confusion

    // Joint confidences and drops.
    double visible_conf_min = 0.55, visible_conf_max = 0.95;
    double visible_drop_prob = 0.02;
    double occluded_drop_prob = 0.3;
    double occluded_conf_min = 0.15, occluded_conf_max = 0.45;
    double keypoint_threshold = 0.15;  // joints under this confidence are reported as (0, 0, 0)

    // Misses.
    double min_box_height_px = 30.0;     // visible box height
    double min_visible_fraction = 0.15;  // only when the dataset has visible_fraction
    int min_visible_joints = 4;          // in-image joints with vis = 2
    double miss_prob = 0.02;             // random misses of otherwise detectable people
    int min_detected_joints = 3;         // after drops; fewer = no detection

    // Box and score.
    int box_from_keypoints = 1;    // 0: the ground-truth visible box (model none)
    double box_margin_frac = 0.1;  // box of the detected joints grown by this share of its height
    double instance_threshold = 0.15;  // detections with a lower score are discarded

    // False positives: expected count per image, box height range.
    double false_positives_per_image = 0.03;
    double false_positive_height_min_px = 40.0, false_positive_height_max_px = 250.0;
  };

  // The parameter table: name (as in --set name=value), unit, meaning; shared by --set
  // parsing, `csrd detect --params` and the docs.
  struct DetectorParamInfo {
    std::string name;
    std::string unit;
    std::string doc;
  };
  const std::vector<DetectorParamInfo>& detector_param_infos();
  std::vector<std::string> detector_model_names();  // none, pifpaf, hard
  // Throws InputError(source, "--model") for an unknown name.
  DetectorParams detector_params_for_model(const std::string& model, const std::string& source);
  // "name=value"; throws InputError(source, name) for unknown names or invalid values.
  void set_detector_param(DetectorParams & params, const std::string& assignment,
                          const std::string& source);
  double detector_param_value(const DetectorParams& params, const std::string& name);
  // Range checks (probabilities in [0, 1], min <= max, ...).
  void validate_detector_params(const DetectorParams& params, const std::string& source);
  // Markdown table of every parameter with its value under each model.
  std::string detector_params_markdown();

  // Why a ground-truth person produced no detection.
  // kNotMatched: a real detector's output (--from) has no detection matching the person.
  enum class MissReason {
    kNone,
    kTooSmall,
    kTooOccluded,
    kTooFewJoints,
    kRandom,
    kLowScore,
    kNotMatched
  };
  const char* miss_reason_name(MissReason reason);

  // What the model did with one ground-truth person (for statistics and tests).
  struct SimulatedPerson {
    int view = 0;
    int subject_id = 0;
    MissReason miss = MissReason::kNone;
    int detection_index = -1;  // index in the view's detections (after sorting), -1 if missed
    int joints_in_image = 0;   // vis > 0
    int joints_dropped = 0;    // vis > 0 but conf 0 in the detection
    std::vector<double> keypoint_errors_px;  // detected joints vs ground truth
  };

  struct FrameDetectionResult {
    FrameDetections detections;
    FrameDetectionIds ids;
    std::vector<SimulatedPerson> people;
    int false_positives = 0;
  };

  // The box a detector sees of an annotated person: bbox_visible when the dataset has
  // it, else the in-image part of bbox_full. False when that box is empty.
  bool detector_visible_box(const ViewSubjectAnnotation& a, const PinholeCamera& camera, Box& box);

  FrameDetectionResult simulate_frame_detections(const FrameAnnotation& frame,
                                                 const DetectorParams& params, uint64_t seed);

  // The frames of a dataset (optionally only one split), read and validated up front.
  std::vector<FrameAnnotation> read_dataset_frames(const std::filesystem::path& root,
                                                   const DatasetManifest& manifest,
                                                   const Split& split);

  // Aggregate statistics printed at the end of `csrd detect`.
  struct DetectionStats {
    int frames = 0, images = 0, people = 0, detections = 0, false_positives = 0;
    std::map<std::string, int> misses;  // by miss_reason_name
    int joints_in_image = 0, joints_dropped = 0;
    std::vector<double> keypoint_errors_px;
    void add(const FrameDetectionResult& result);
    double median_keypoint_error_px() const;
    double keypoint_error_quantile_px(double q) const;
    std::string summary() const;  // multi-line, human readable
  };

  // The model run over frames of a dataset (what `csrd detect` does without --from).
  struct DatasetDetections {
    DetectionSet detections;
    DetectionIdSet ids;
    DetectionStats stats;
  };
  DatasetDetections simulate_dataset_detections(const std::vector<FrameAnnotation>& frames,
                                                const DetectorParams& params, uint64_t seed);

  // Every parameter by name (for provenance and cache keys).
  Json detector_params_json(const DetectorParams& params);

}  // namespace csrd
