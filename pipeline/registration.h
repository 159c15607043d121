// Registration (pipeline/README.md): camera selection among the SAM candidates,
// subject matching (two views greedy by distance; many views union-find + the
// hierarchical split of supplementary Algorithm 1), fusion, and csrd's own consensus
// pose estimation.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/predictions.h"
#include "pipeline/loconet.h"
#include "pipeline/sam.h"

namespace csrd {

// What the pipeline knows about one view of one frame: LocoNet output per detection and
// the appearance similarity to other views. Nothing here comes from ground truth, except
// `true_cameras`, which only the oracle-cameras method is given.
struct ViewObservation {
  int view = 0;
  std::vector<BevPoint> points;  // per detection, in this view's ego frame
};

struct FrameObservation {
  int frame = 0;
  std::vector<ViewObservation> views;  // views[0] is the reference view
  // similarity[{a, b}] (a < b, indices into views): rows = detections of a, cols = of b.
  std::map<std::pair<int, int>, MatX> similarity;
  const MatX& sim(int a, int b) const { return similarity.at({a, b}); }
  double sim(int a, int i, int b, int j) const;  // any order of a, b
  // PoseEstimator::kTruth only: the annotated pose of each non-reference view (by view
  // number) in the reference view's ego frame.
  std::map<int, RelativePose> true_cameras;
};

// kSam: the paper's camera selection among the top-K pair candidates. kConsensus: csrd's
// consensus over every single-pair candidate. kRigidConsensus: also two-pair rigid fits,
// whose rotation comes from the two positions and not from the (noisier) face yaws.
// kTruth (oracle): the annotated poses of FrameObservation::true_cameras, so that what
// follows (matching, fusion) can be measured apart from the camera stage.
enum class PoseEstimator { kSam, kConsensus, kRigidConsensus, kTruth };
// kConstrained: union-find over the gated pairs, then the hierarchical split (the paper).
// kGreedyMerge (csrd): the two-view greedy one-to-one matching generalised to many views:
// pairs in matching order, two clusters merged only when they share no view and every
// cross pair of members lies within the distance gate, so a chain of look-alikes cannot
// pull several people into one cluster and no split is needed.
enum class MultiViewMatching { kConstrained, kNoConstraints, kPairwise, kGreedyMerge };
// Fusion of a cluster with more than two members: the member nearest the centroid (paper
// Eq. 5) or the mean position and circular mean yaw of all members (two members: the mean).
enum class SubjectFusion { kCentroidMember, kMean };

// Noise of a LocoNet point p in its view's ego frame: mostly along the viewing ray (the
// distance follows from the body's apparent size, and heights differ), little across it
// (the bearing comes from the pixels). Covariance
//   C(p) = floor² I + (along_per_m |p|)² u uᵀ + (cross_per_m |p|)² v vᵀ,  u = p / |p|, v ⟂ u.
// When enabled, the pose refinements weight each residual by the inverse of its members'
// covariances (rotated into the common frame) instead of the isotropic
// RefinementOptions::sigma_pos_m, and the mean fusion becomes the information-weighted
// mean, which for two views intersects the two rays. With more views the bearings constrain the
// poses too (three rays must meet), which the isotropic weights throw away. Defaults: LocoNet's
// measured error (csrd train --evaluate-only) plus a floor.
struct RayNoiseModel {
  bool enabled = false;
  double floor_m = 0.2;
  double along_per_m = 0.06;
  double cross_per_m = 0.01;
  // > 0: subject matching measures the distance of two nodes as this many meters per unit
  // of Mahalanobis distance under their two covariances (0 = Euclidean).
  double match_scale_m = 0.0;
  // The same for the inliers of the pairwise pose consensus (radius consensus_radius_m).
  double consensus_scale_m = 0.0;
  std::string check() const;  // "" when valid, else which field is wrong and why
};

// Stage 1, cameras: pose hypotheses between two views and their selection or consensus.
struct PoseOptions {
  PoseEstimator estimator = PoseEstimator::kSam;
  CameraSelection selection = CameraSelection::kCentroid;  // kSam
  int top_k = 3;                                           // kSam: candidate pairs
  uint64_t seed = 1;                                       // for CameraSelection::kRandom
  // Consensus estimators with more than two views: estimate every view pair and chain the
  // poses along a maximum spanning tree of their inlier scores rooted at the reference
  // (instead of each view against the reference alone).
  bool pose_tree = false;
  // Consensus (csrd's own): inlier radius, yaw gate, similarity gate of hypotheses.
  double consensus_radius_m = 1.0;
  double consensus_angle_deg = 60.0;
  double consensus_min_similarity = 0.0;
  // Two-pair hypotheses: the two ego distances must agree within this, the two points
  // must be at least this far apart, and each pair's yaw difference must lie within the
  // yaw gate of the fitted rotation.
  double rigid_distance_tolerance_m = 1.0;
  double rigid_min_separation_m = 1.0;
  double rigid_angle_deg = 90.0;
  // Consensus estimators: also the hypotheses that a detection is the other view's camera
  // wearer (alone, and paired with the other view's detection of this view's wearer).
  // A hypothesis also scores the detection nearest each camera centre within the radius
  // as an inlier of this weight (> ~1.2 lets two random people near the two centres
  // outvote one real match).
  bool wearer_hypotheses = false;
  double wearer_radius_m = 1.5;
  double wearer_weight = 1.0;
  std::string check() const;
};

// Least-squares pose refinement: after each pairwise consensus and, with more than two
// views, jointly over all views against the subjects they share.
struct RefinementOptions {
  double sigma_pos_m = 0.5;     // position residual scale (without the ray-noise model)
  double sigma_yaw_deg = 20.0;  // yaw residual scale
  // More than two views: rounds of joint pose refinement (every view against the
  // subjects it shares with all others, then matching again); 0 = off.
  int joint_rounds = 0;
  std::string check() const;
};

// Stages 2-3, subjects: cross-view pairs inside the gates, then clusters.
struct MatchingOptions {
  MultiViewMatching method = MultiViewMatching::kConstrained;
  double max_distance_m = 2.0;
  double min_similarity = 0.25;  // tuned on the train split (csrd tune)
  double max_angle_deg = 180.0;  // 180 = off, as in the authors' code
  // Two-view matching order: ascending distance minus this many meters per unit of
  // similarity (0 = by distance alone, as the paper).
  double similarity_weight_m = 0.0;
  // Gate with more than two views (union-find + split), where a low gate lets one
  // cluster swallow several people; < 0 = min_similarity.
  double multiview_min_similarity = -1.0;
  // kGreedyMerge: every two members of a cluster within this distance (<= 0: the
  // distance gate max_distance_m).
  double merge_max_spread_m = 0.0;
  std::string check() const;
};

// Stage 0: the observation registration starts from (pipeline.h make_observation).
// Where each detection's point comes from. kLocoNet: LocoNet on the keypoints (the VTM).
// kTruth, kTruthYaw (oracles): for every detection the id sidecar matches to a subject,
// the subject's annotated position and face yaw in the view's ego frame, or the annotated
// yaw alone with LocoNet's position; unmatched detections keep LocoNet's point. They
// measure the registration apart from the VTM.
enum class SubjectSource { kLocoNet, kTruth, kTruthYaw };

struct ObservationOptions {
  SubjectSource subjects = SubjectSource::kLocoNet;
  // Each point's face yaw fused with the facing network's reading of its crop
  // (facing_network.h fused_yaw_deg); LocoNet's yaw alone otherwise.
  bool crop_facing = false;
  double crop_facing_weight = 1.0;  // of the crop's vector against LocoNet's unit vector
  std::string check() const;
};

// Stage 4: one point per cluster.
struct FusionOptions {
  SubjectFusion method = SubjectFusion::kCentroidMember;
};

struct RegistrationParams {
  ObservationOptions observation;
  PoseOptions pose;
  RefinementOptions refinement;
  MatchingOptions matching;
  FusionOptions fusion;
  RayNoiseModel ray_noise;    // every stage's point noise when enabled
  std::string check() const;  // the first stage's complaint, prefixed by the stage
};

// C(p) of the model above, in p's own frame (isotropic floor² I at the origin).
Eigen::Matrix2d ray_noise_covariance(const BevPoint& point_in_view, const RayNoiseModel& model);

struct RegisteredSubject {
  BevPoint point;                     // reference frame
  std::vector<DetectionRef> members;  // reference-view detection first when there is one
};

struct FrameRegistration {
  std::map<int, RelativePose> cameras;  // non-reference views that could be registered
  std::vector<RegisteredSubject> subjects;
};

FrameRegistration register_frame(const FrameObservation& obs, const RegistrationParams& params);

// Consensus over every candidate pair (and with kRigidConsensus every two-pair rigid
// fit), then least-squares rigid refinement on the inliers (positions and yaws).
// Exposed for tests. Empty when either view is empty.
// `score` (when not null) receives the refined pose's inlier score.
std::optional<RelativePose> consensus_pose(const std::vector<BevPoint>& ref,
                                           const std::vector<BevPoint>& unr, const MatX& sim,
                                           const PoseOptions& pose,
                                           const RefinementOptions& refinement,
                                           const RayNoiseModel& noise, double* score = nullptr);

// Supplementary Algorithm 1 on one cluster: members as (view index, detection) with
// the similarity callback; returns clusters with at most one member per view.
std::vector<std::vector<std::pair<int, int>>> split_cluster(
    std::vector<std::pair<int, int>> members, const FrameObservation& obs, double min_similarity);

}  // namespace csrd
