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
#include "core/json_io.h"
#include "core/person_view_context.h"
#include "core/split.h"

namespace csrd {

struct DetectorParams {
  std::string model = "pifpaf";  // preset the values came from

  // Keypoint noise: sigma_px = max(sigma_min_px, sigma_height_frac * person height in
  // pixels) * the joint group's scale (occluded joints: * occluded_sigma_scale), about
  // the true joint moved down the image by the group's offset (a share of the height):
  // where a detector places the joint on average.
  double sigma_height_frac = 0.015;
  double sigma_min_px = 0.7;
  double sigma_scale_head = 0.8;  // nose, eyes, ears
  double sigma_scale_shoulders = 1.0;
  double sigma_scale_elbows = 1.2;
  double sigma_scale_wrists = 1.6;
  double sigma_scale_hips = 1.3;  // the joint is inside the body, hard to place
  double sigma_scale_knees = 1.2;
  double sigma_scale_ankles = 1.6;
  double offset_head_frac = 0.0, offset_shoulders_frac = 0.0, offset_elbows_frac = 0.0,
         offset_wrists_frac = 0.0, offset_hips_frac = 0.0, offset_knees_frac = 0.0,
         offset_ankles_frac = 0.0;
  // Occluded (vis 1) joints that are kept: sigma * the group's occluded scale.
  double occluded_scale_head = 2.0, occluded_scale_shoulders = 2.0, occluded_scale_elbows = 2.0,
         occluded_scale_wrists = 2.0, occluded_scale_hips = 2.0, occluded_scale_knees = 2.0,
         occluded_scale_ankles = 2.0;
  // ... times these when one / two or more other people cover the person: a joint hidden
  // by another person is guessed worse than one the body itself hides.
  double occluded_scale_overlap_1 = 1.0, occluded_scale_overlap_2 = 1.0;
  // Heavy tail: with this probability a joint lands outlier_sigma_scale times farther.
  // (outlier_prob for a person alone in the box, _overlap_1 / _overlap_2 when one / two or
  // more other people cover it: in crowds joints jump to a neighbour).
  double outlier_prob = 0.02, outlier_prob_overlap_1 = 0.02, outlier_prob_overlap_2 = 0.02;
  double outlier_sigma_scale = 5.0;
  // Whole-body left/right confusion, by which way the person faces the camera.
  double swap_prob_front = 0.02, swap_prob_side = 0.02, swap_prob_back = 0.02;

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
  // recall_model = 1: a detectable person is found with probability sigmoid(recall_bias
  // + recall_log_height * l (l = ln(visible height / 100 px)) + recall_height_lt50 [visible
  // height < 50 px] + recall_height_50_100 [50-100 px] + recall_visible * (visible
  // fraction - 1) + recall_visible_lt25 [< 25 % visible] + recall_visible_25_50 +
  // recall_visible_50_75 + recall_log_height_visible * l * (visible fraction - 1) (small
  // people stay recognisable when partly hidden; near people hidden by half do not) +
  // recall_overlap_1 [one other person covers the box] + recall_overlap_2 [two or more] +
  // recall_truncated [cut by the image border]). The buckets are those of the detection
  // statistics, so a fit reproduces each bucket's recall.
  int recall_model = 0;
  double recall_bias = 0.0, recall_log_height = 0.0, recall_height_lt50 = 0.0,
         recall_height_50_100 = 0.0, recall_visible = 0.0, recall_visible_lt25 = 0.0,
         recall_visible_25_50 = 0.0, recall_visible_50_75 = 0.0, recall_log_height_visible = 0.0,
         recall_overlap_1 = 0.0, recall_overlap_2 = 0.0, recall_truncated = 0.0;
  int min_detected_joints = 3;  // after drops; fewer = no detection

  // Box and score.
  int box_from_keypoints = 1;    // 0: the ground-truth visible box (model none)
  double box_margin_frac = 0.1;  // box of the detected joints grown by this share of its height
  // With box_from_keypoints = 0, a box detector's error around the visible box: each edge
  // moves outward by (offset + sigma * z) * visible height, z standard normal (times
  // box_outlier_sigma_scale with box_outlier_prob), sigma grown by box_sigma_occluded_scale
  // per unit of hidden fraction. All zero: the exact visible box.
  double box_offset_x_frac = 0.0, box_offset_top_frac = 0.0, box_offset_bottom_frac = 0.0;
  double box_sigma_x_frac = 0.0, box_sigma_top_frac = 0.0, box_sigma_bottom_frac = 0.0;
  double box_sigma_occluded_scale = 0.0;
  double box_outlier_prob = 0.0, box_outlier_sigma_scale = 1.0;
  double instance_threshold = 0.15;  // detections with a lower score are discarded

  // Duplicates: a second, lower-scored detection of a detected person (box detectors'
  // double boxes), its joints moved by duplicate_sigma_frac * person height.
  double duplicate_prob = 0.0;
  double duplicate_sigma_frac = 0.05;

  // False positives on the background: expected count per image, box height range.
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
// The detector models a name selects: simulated with built-in parameters, simulated with
// a shipped calibration file (assets/models/detector_<name>.json), or the real pretrained
// detector that detectors/ runs on the images (no parameters here).
enum class DetectorModelKind { kSimulated, kCalibrated, kReal };
struct DetectorModelInfo {
  std::string name;
  DetectorModelKind kind;
  std::string description;
};
// Every named model, in the order tables and help list them.
const std::vector<DetectorModelInfo>& detector_models();
// Their names; "real" last.
std::vector<std::string> detector_model_names();
// "name (description), ..." for help texts; a calibration file is accepted too.
std::string detector_models_help();
bool is_real_detector_model(const std::string& model);
inline constexpr const char* kDefaultDetectorModel = "movenet";
// A simulated model by name, or a calibration file (csrd calibrate-detector) by path (a
// name ending in .json). Throws InputError(source, "--model") for an unknown name, the
// real detector (it has no parameters) or a bad file.
DetectorParams detector_params_for_model(const std::string& model, const std::string& source);
std::filesystem::path detector_calibration_path(const std::string& model);
// The detection probability of recall_model = 1 for a person seen as `context`.
double recall_probability(const DetectorParams& params, const PersonViewContext& context);
// The parameters as a calibration file holds them (every field; "model" names the
// model) and back; reading names `file` and the field in its errors.
Json detector_params_json(const DetectorParams& params);
DetectorParams detector_params_from_json(const Json& json, const std::string& file);
// "name=value"; throws InputError(source, name) for unknown names or invalid values.
void set_detector_param(DetectorParams& params, const std::string& assignment,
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
  kNotMatched,
  kRecallModel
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

FrameDetectionResult simulate_frame_detections(const FrameAnnotation& frame,
                                               const DetectorParams& params, uint64_t seed);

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

}  // namespace csrd
