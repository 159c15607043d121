// VTM / LocoNet (spec/registration.md §1): 17 keypoints of one detection -> the
// subject's ground position (x, y) in the view's ego BEV frame (x forward, y left,
// meters) and its face yaw (degrees, counter-clockwise, 0 = facing along +x).
//
// Input encoding (51 numbers): the 17 keypoints normalised with the *assumed* pinhole of
// the image size (never the true intrinsics), `10·(u−cx)/fx, 10·(v−cy)/fy`, interleaved
// (34 numbers; 0 for a missing joint), then a 17-dim mask (1 = joint detected, conf > 0).
// The mask makes "missing" explicit: a missing joint and a joint on the principal point
// encode differently. Output: (x/10, y/10, sin yaw, cos yaw).
#pragma once

#include <filesystem>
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
constexpr int kLocoNetOutputs = 4;
constexpr double kLocoNetPositionScaleM = 10.0;  // output units: 10 m

VecX encode_keypoints(const Detection& detection, const AssumedPinhole& pinhole);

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

class LocoNet {
 public:
  LocoNet() = default;
  LocoNet(const MlpConfig& config, uint64_t seed) : net_(config, seed) {}

  // Weight file format: pipeline/README.md ("csrd-mlp 1" + JSON header + float32 tensors).
  static LocoNet load(const std::filesystem::path& path);
  void save(const std::filesystem::path& path) const;

  std::vector<BevPoint> predict(const std::vector<Detection>& detections,
                                const AssumedPinhole& pinhole) const;
  static BevPoint decode(const Eigen::Ref<const VecX>& out);

  ResidualMlp& net() { return net_; }
  const ResidualMlp& net_const() const { return net_; }
  Json& info() { return info_; }  // free-form training provenance stored in the header
  const Json& info_const() const { return info_; }

 private:
  ResidualMlp net_;
  Json info_ = Json::object();
};

struct LocoNetSample {
  VecX input;
  BevPoint target;
};

struct LocoNetTrainOptions {
  MlpConfig net;
  int epochs = 60;
  int batch = 256;
  double lr = 1e-3;
  double lr_final = 1e-5;  // cosine decay to this
  double weight_decay = 1e-4;
  uint64_t seed = 1;
};

struct LocoNetEval {
  int count = 0;
  double pos_mean_m = 0, pos_median_m = 0, yaw_mean_deg = 0, yaw_median_deg = 0;
};
LocoNetEval evaluate_loconet(const LocoNet& net, const std::vector<LocoNetSample>& samples);

// Deterministic: the seed fixes the init, the shuffles and the dropout masks.
// `progress(epoch, train_loss)` is called after every epoch when set.
LocoNet train_loconet(const std::vector<LocoNetSample>& samples, const LocoNetTrainOptions& options,
                      const std::function<void(int, double)>& progress = {});

// The weights shipped in assets/models/ for a preset ("csrd2" -> loconet_csrd2.bin).
std::filesystem::path default_loconet_path(const std::string& preset);

}  // namespace csrd
