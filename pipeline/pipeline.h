// Running a registration method over a dataset: observation of each frame (LocoNet on
// the keypoints, appearance from the image crops), registration, and the submission
// record. The methods' inputs are the images, the detections and the image size only;
// the oracles alone also read ground truth (and say so in their names): `oracle-ids`
// the id sidecar, `oracle-cameras` the annotated camera poses, `oracle-vtm` the sidecar
// and the annotated subjects.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/dataset_manifest.h"
#include "core/detections.h"
#include "core/predictions.h"
#include "core/split.h"
#include "pipeline/appearance.h"
#include "pipeline/appearance_metric.h"
#include "pipeline/facing_network.h"
#include "pipeline/loconet.h"
#include "pipeline/registration.h"
#include "pipeline/reid_network.h"

namespace csrd {

// kLearnedMetric: the re-id metric fitted on the train split (appearance_metric.h);
// kCnn: the re-id network's calibrated cosine (reid_network.h); kCnnSelfSupervised: the
// same with per-dimension weights trained by self-supervision (self_supervision.h).
enum class AppearanceMode {
  kHistogram,
  kSelfSupervised,
  kLearnedMetric,
  kCnn,
  kCnnSelfSupervised,
  kOracleIds
};
bool uses_reid_network(AppearanceMode mode);
bool uses_histograms(AppearanceMode mode);  // the HSV part histograms (appearance.h)

struct MethodSpec {
  std::string name;
  std::string description;
  RegistrationParams params;
  AppearanceMode appearance = AppearanceMode::kHistogram;
};

// Tuned defaults (assets/models/registration_<preset>.json, written by csrd tune).
struct TunedParams {
  // Gates with the untrained histogram similarity (bevsee-noselfsup) ...
  double min_similarity = 0.25;
  double max_angle_deg = 180.0;
  // ... and with the self-supervised one (every other non-oracle method).
  double selfsup_min_similarity = 0.25;
  double selfsup_max_angle_deg = 180.0;
  double consensus_min_similarity = 0.0;
  VecX selfsup_weights;  // per-bin weights of the self-supervised metric; empty = none
  // ... and with the learned re-id metric (bevsee-reid, csrd-reid); empty metric = none.
  double reid_min_similarity = 0.5;
  double reid_max_angle_deg = 180.0;
  double reid_rigid_min_similarity = 0.5;             // csrd-reid's matching gate ...
  double reid_rigid_consensus_min_similarity = 0.0;   // ... its hypothesis/inlier gate
  double reid_rigid_match_similarity_weight_m = 0.0;  // ... its matching order
  double reid_rigid_multiview_min_similarity = -1.0;  // ... and its > 2-view gate (< 0: none)
  AppearanceMetric reid_metric;
  // ... and with the re-id network (bevsee, bevsee-cnn, csrd-*-cnn); null = none.
  std::shared_ptr<const ReidNetwork> reid_network;
  double cnn_min_similarity = 0.5;
  double cnn_max_angle_deg = 180.0;
  double cnn_selfsup_min_similarity = 0.5;
  double cnn_selfsup_max_angle_deg = 180.0;
  VecX cnn_selfsup_weights;  // per-dimension weights of the embedding's cosine; empty = none
  // The facing network the file names ("facing"/"network"; the -facing methods); null = none.
  std::shared_ptr<const FacingNetwork> facing_network;
};
// Defaults when `path` does not exist. The networks the file names ("cnn"/"network",
// "facing"/"network") are loaded from beside the file.
TunedParams read_tuned_params(const std::filesystem::path& path);
// `load_network` false leaves the networks null (the file's other fields still checked).
TunedParams tuned_params_from_json(const Json& json, const std::string& file,
                                   bool load_network = true);
void write_tuned_params(const std::filesystem::path& path, const TunedParams& tuned,
                        const Json& provenance);
std::filesystem::path default_tuned_params_path(const std::string& preset);

// The preset whose shipped models (LocoNet weights, tuned parameters) serve datasets of
// `dataset_preset`: its own when assets/models/loconet_<preset>.bin exists, else csrd2's.
// Presets without a train split (csrd5, csrd5-hard) share csrd2's camera model and
// image size, so the models trained on csrd2's train split apply to them unchanged.
std::string model_preset(const std::string& dataset_preset);

// The bundled methods (method_names, method_spec) are defined in pipeline/methods.h.

// Per-frame inputs of the pipeline (no ground truth).
struct FrameInputs {
  int frame = 0;
  const FrameDetections* detections = nullptr;
  std::vector<std::filesystem::path> images;  // per view of `detections`, may be empty
  int width = 0, height = 0;
};

// What the pipeline computes per view once, shared by every method.
struct ViewFeatures {
  int view = 0;
  std::vector<BevPoint> points;
  std::vector<VecX> appearance;  // empty without an image
  std::vector<VecX> reid;  // the re-id network's embeddings; empty without an image or network
  // The facing network's vector per detection (FacingNetwork::facing_of_crops); empty
  // without an image or network.
  std::vector<Vec2> crop_facing;
};
// `reid` null: no network embeddings; `facing` null: no crop facing; `histograms` false: no
// HSV histograms (`appearance` empty; for runs whose methods all use the networks).
std::vector<ViewFeatures> extract_features(const FrameInputs& in, const LocoNet& loconet,
                                           const ReidNetwork* reid = nullptr,
                                           const FacingNetwork* facing = nullptr,
                                           bool histograms = true);

// The annotated subject of each detection in its view's ego frame (position and face yaw),
// by view and detection index; nullopt for a detection the id sidecar matches to no subject.
using FrameSubjectTruth = std::map<int, std::vector<std::optional<BevPoint>>>;

// The method's observation of a frame: its points (face yaws fused with the crop facing
// when its observation options say so) and the similarity matrices of its appearance mode;
// `tuned` supplies the self-supervised weights or the learned metric. `oracle_ids` is for
// AppearanceMode::kOracleIds only, `subject_truth` for the SubjectSource oracles only.
FrameObservation make_observation(int frame, const std::vector<ViewFeatures>& views,
                                  const MethodSpec& method, const TunedParams& tuned,
                                  const FrameDetectionIds* oracle_ids,
                                  const FrameSubjectTruth* subject_truth = nullptr);

FramePrediction to_frame_prediction(int frame, const std::vector<ViewFeatures>& views,
                                    const FrameRegistration& reg);

// Frames of `split` with detections, in frame order.
std::vector<FrameInputs> frame_inputs(const std::filesystem::path& root,
                                      const DatasetManifest& manifest,
                                      const DetectionSet& detections, const Split& split,
                                      bool use_images);

// What the oracle methods read and no other method is given.
struct OracleTruth {
  std::optional<DetectionIdSet> ids;  // the id sidecar: oracle-ids (AppearanceMode::kOracleIds)
  // The annotated ground pose in world of each camera, by frame and view: oracle-cameras
  // (PoseEstimator::kTruth).
  std::optional<std::map<int, std::map<int, Pose2>>> cameras;
  // The annotated subject of each detection, by frame: oracle-vtm (SubjectSource kTruth,
  // kTruthYaw).
  std::optional<std::map<int, FrameSubjectTruth>> subjects;
};
bool reads_detection_ids(const MethodSpec& method);
bool reads_camera_truth(const MethodSpec& method);
bool reads_subject_truth(const MethodSpec& method);
// The cameras of OracleTruth from the annotations of the split's frames.
std::map<int, std::map<int, Pose2>> read_camera_truth(const std::filesystem::path& root,
                                                      const DatasetManifest& manifest,
                                                      const Split& split);
// The subjects of OracleTruth: every detection of the split's frames that the id sidecar
// matches to an annotated subject, in its camera's ego frame.
std::map<int, FrameSubjectTruth> read_subject_truth(const std::filesystem::path& root,
                                                    const DatasetManifest& manifest,
                                                    const Split& split,
                                                    const DetectionSet& detections,
                                                    const DetectionIdSet& ids);

// Runs a method over the frames. `oracle` must hold what an oracle method reads and be
// null for every other method (so a non-oracle method cannot see ground truth).
Predictions run_method(const MethodSpec& method, const std::vector<FrameInputs>& frames,
                       const LocoNet& loconet, const std::string& dataset_id,
                       const TunedParams& tuned, const OracleTruth* oracle);

// Several methods over the same frames: each frame's features are computed once and
// shared, frames run in parallel (results do not depend on the thread count). One
// Predictions per method, in the order given; `oracle` as for run_method (required when
// an oracle method is among them; each method is given only what it reads).
std::vector<Predictions> run_methods(const std::vector<MethodSpec>& methods,
                                     const std::vector<FrameInputs>& frames, const LocoNet& loconet,
                                     const std::string& dataset_id, const TunedParams& tuned,
                                     const OracleTruth* oracle);

// What `csrd register` and `csrd bench` do: reads the manifest (frame list, image size,
// image paths) and the detections, checks the detections belong to the dataset, and runs
// the methods over the frames of the split (features computed once for all of them).
// The id sidecar and the annotations are read only when an oracle method that reads them
// is among them.
struct RegisterRequest {
  std::filesystem::path dataset, detections, detections_gt;  // gt: oracle-ids only
  std::vector<std::string> methods = {"bevsee"};
  Split split = "test";
  std::filesystem::path loconet, params;  // empty = the preset's shipped files
  bool use_images = true;
};
// One Predictions per method, in the order of request.methods.
std::vector<Predictions> register_dataset(const RegisterRequest& request);

}  // namespace csrd
