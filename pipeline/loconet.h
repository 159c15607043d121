// VTM / LocoNet (pipeline/README.md): 17 keypoints of one detection -> the
// subject's ground position (x, y) in the view's ego BEV frame (x forward, y left,
// meters) and its face yaw (degrees, counter-clockwise, 0 = facing along +x).
//
// Input encoding (51 numbers): the 17 keypoints normalised with the *assumed* pinhole of
// the image size (never the true intrinsics), `10·(u−cx)/fx, 10·(v−cy)/fy`, interleaved
// (34 numbers; 0 for a missing joint), then 17 numbers, one per joint: 0 for a missing
// joint, else 1 (KeypointInput::kMask, the shipped weights) or its confidence clamped to
// (0, 1] (kConfidence). The slot makes "missing" explicit: a missing joint and a joint on
// the principal point encode differently. The confidence would also tell a joint the
// detector saw from one it placed behind the body (the face of a person seen from behind),
// but a network trained on the simulated detector's confidences reads the real detector's
// wrongly (pipeline/README.md, LocoNet), so the shipped weights read the mask. Output: (x/10, y/10,
// sin yaw, cos yaw), either in the ego frame (the first shipped weights) or in the detection's ray
// frame: the ego frame turned by the bearing of the body's centre pixel, so the network predicts a
// distance along the ray and the yaw relative to the ray (what the keypoints actually show), and
// the bearing, known from the pixel, is added back exactly.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/detections.h"
#include "core/json_io.h"
#include "pipeline/mlp.h"

namespace csrd {

// The LocoNet pinhole for a W x H image: fx = W·5.7/7.2, fy = H·5.7/5.4, centre W/2, H/2.
struct AssumedPinhole {
  double fx = 1, fy = 1, cx = 0, cy = 0;
  static AssumedPinhole for_image(int width, int height);
};

constexpr int kLocoNetInputs = 2 * kNumCocoJoints + kNumCocoJoints;
enum class KeypointInput { kMask, kConfidence };
constexpr int kLocoNetOutputs = 4;
constexpr double kLocoNetPositionScaleM = 10.0;  // output units: 10 m

VecX encode_keypoints(const Detection& detection, const AssumedPinhole& pinhole,
                      KeypointInput input = KeypointInput::kMask);

// Bearing (degrees, counter-clockwise from the optical axis, as the ego frame's yaw) of
// the mean of the detected shoulders and hips (else of every detected joint) of an
// encoded input; 0 when no joint is detected.
double ray_bearing_deg(const Eigen::Ref<const Eigen::VectorXd>& input);

enum class LocoNetFrame { kEgo, kRay };

// One subject seen from one view, in that view's ego BEV frame.
struct BevPoint {
  double x = 0, y = 0;  // meters
  double yaw_deg = 0;   // wrapped to (-180, 180]
};

// Training loss (mean over the batch): smooth L1 (Huber, delta 0.1 = 1 m) on the scaled
// position and squared error on (sin, cos). `grad` (same shape as `out`) receives
// d loss / d out when not null.
double loconet_loss(const MatX& out, const MatX& target, MatX* grad);
MatX loconet_target(const std::vector<BevPoint>& points);
BevPoint to_ray_frame(const BevPoint& point_in_ego, double bearing_deg);
BevPoint from_ray_frame(const BevPoint& point_in_ray, double bearing_deg);

class LocoNet {
 public:
  LocoNet() = default;
  LocoNet(const MlpConfig& config, uint64_t seed, LocoNetFrame frame = LocoNetFrame::kRay,
          KeypointInput input = KeypointInput::kMask)
      : net_(config, seed), frame_(frame), input_(input) {}

  // Weight file format: pipeline/README.md ("csrd-mlp 1" + JSON header + float32 tensors).
  static LocoNet load(const std::filesystem::path& path);
  // The same for a file's bytes; `file` names it in errors. Sizes are checked against
  // the bytes before anything is allocated.
  static LocoNet from_bytes(const std::string& bytes, const std::string& file);
  void save(const std::filesystem::path& path) const;

  std::vector<BevPoint> predict(const std::vector<Detection>& detections,
                                const AssumedPinhole& pinhole) const;
  // One network output (for its encoded input) -> the point in the ego frame.
  BevPoint decode(const Eigen::Ref<const VecX>& out, const Eigen::Ref<const VecX>& input) const;
  LocoNetFrame frame() const { return frame_; }
  KeypointInput keypoint_input() const { return input_; }  // how predict encodes detections

  // The network's outputs for encoded inputs (features x batch), by the float32 inference
  // (FrozenMlp) that predict runs: a loaded net keeps its frozen copy, any other freezes its
  // current weights for the call.
  MatX forward(const MatX& input) const;

  // Mutable access, for training; drops a loaded net's frozen copy.
  ResidualMlp& net() {
    frozen_.reset();
    return net_;
  }
  const ResidualMlp& net_const() const { return net_; }
  Json& info() { return info_; }  // free-form training provenance stored in the header
  const Json& info_const() const { return info_; }

 private:
  ResidualMlp net_;
  std::shared_ptr<const FrozenMlp> frozen_;
  LocoNetFrame frame_ = LocoNetFrame::kRay;
  KeypointInput input_ = KeypointInput::kMask;
  Json info_ = Json::object();
};

struct LocoNetSample {
  VecX input;
  BevPoint target;  // ego frame
};

// The same person seen in the mirrored image: u -> 2 cx - u, left and right joints
// swapped, y -> -y, yaw -> -yaw. The camera model is left-right symmetric, so this is
// another valid sample.
LocoNetSample mirrored(const LocoNetSample& sample);

// The sample's target in the network's output frame (ego, or turned by the ray bearing).
BevPoint target_in_output_frame(const LocoNetSample& sample, LocoNetFrame frame);

struct LocoNetTrainOptions {
  MlpConfig net;
  int epochs = 60;
  int batch = 256;
  double lr = 1e-3;
  double lr_final = 1e-5;  // cosine decay to this
  double weight_decay = 1e-4;
  uint64_t seed = 1;
  LocoNetFrame frame = LocoNetFrame::kRay;
  KeypointInput keypoint_input = KeypointInput::kMask;  // the samples' encoding
  bool mirror = true;                                   // add every sample's mirror image
};

// Position errors split along the true point's viewing ray (distance) and across it
// (lateral), per distance band: the shape of the noise that RayNoiseModel describes.
struct LocoNetRayErrorBand {
  double min_distance_m = 0, max_distance_m = 0;
  int count = 0;
  // Robust standard deviations (1.4826 MAD) and means of the signed errors.
  double along_sigma_m = 0, cross_sigma_m = 0, along_mean_m = 0, cross_mean_m = 0;
  double yaw_mean_deg = 0, yaw_median_deg = 0;
};

struct LocoNetEval {
  int count = 0;
  double pos_mean_m = 0, pos_median_m = 0, yaw_mean_deg = 0, yaw_median_deg = 0;
  std::vector<LocoNetRayErrorBand> ray_bands;  // 0-5, 5-10, 10-15, 15-20, 20+ m
};
LocoNetEval evaluate_loconet(const LocoNet& net, const std::vector<LocoNetSample>& samples);

// Deterministic: the seed fixes the init, the shuffles and the dropout masks.
// `progress(epoch, train_loss)` is called after every epoch when set.
LocoNet train_loconet(const std::vector<LocoNetSample>& samples, const LocoNetTrainOptions& options,
                      const std::function<void(int, double)>& progress = {});

// The weights shipped in assets/models/ for a preset ("csrd2" -> loconet_csrd2.bin).
std::filesystem::path default_loconet_path(const std::string& preset);

}  // namespace csrd
