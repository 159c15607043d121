// Fine-tuning LocoNet with the paper's camera loss (Eq. 4, pipeline/README.md).
// A subject detected in two views of a train frame is one SAM candidate: the two
// LocoNet outputs give δ, δθ (pose_from_pair), and the loss
// ‖δ − δ_gt‖ + w·|wrap(δθ − δθ_gt)| (meters + radians) is back-propagated through
// pose_from_pair and the ray-frame decode into the network. Unlike the supervised
// per-subject loss it weighs a yaw error by the subject's distance, and it only asks
// the two views of one person to agree with each other.
//
// The true relative pose comes from the two targets: one subject seen in both views
// fixes it exactly (same ground point and heading in both ego frames). The pairing
// reads the id sidecar, so this is training only (csrd train).
#pragma once

#include <functional>
#include <vector>

#include "pipeline/loconet.h"
#include "pipeline/sam.h"
#include "pipeline/training_data.h"

namespace csrd {

// One candidate: indices into the sample list, `ref` and `unr` the same subject of one
// frame in two different views.
struct CameraLossPair {
  int ref = 0, unr = 0;
};

// Every same-subject cross-view pair, in both orders, in sample order.
std::vector<CameraLossPair> camera_loss_pairs(const std::vector<TrainingSample>& samples);

// The loss of one candidate from the two network outputs (kLocoNetOutputs each) and
// their encoded inputs (for the ray bearing). When the gradients are not null they
// receive d loss / d out of each.
double camera_pair_loss(const Eigen::Ref<const VecX>& out_ref, const Eigen::Ref<const VecX>& in_ref,
                        const Eigen::Ref<const VecX>& out_unr, const Eigen::Ref<const VecX>& in_unr,
                        LocoNetFrame frame, const RelativePose& truth, double yaw_weight,
                        VecX* grad_ref, VecX* grad_unr);

struct CameraLossOptions {
  int epochs = 3;
  int batch_pairs = 128;
  double lr = 1e-4;
  double lr_final = 1e-6;  // cosine decay to this
  double weight_decay = 1e-4;
  double yaw_weight = 1.0;         // the paper's δθ term (0 = "w/o GT δθ")
  double supervised_weight = 0.0;  // per-subject pre-training loss added on the same samples
  bool mirror = true;              // add every pair's mirror image
  uint64_t seed = 1;
};

// Errors of the single-pair candidates against the truth.
struct CameraPairEval {
  int count = 0;
  double pos_mean_m = 0, pos_median_m = 0, yaw_mean_deg = 0, yaw_median_deg = 0;
  double loss_mean = 0;  // the camera loss with yaw weight 1
};
CameraPairEval evaluate_camera_pairs(const LocoNet& net, const std::vector<LocoNetSample>& samples,
                                     const std::vector<CameraLossPair>& pairs);

// Deterministic: the seed fixes the shuffles and the dropout masks. `progress(epoch,
// mean camera loss)` is called after every epoch when set.
LocoNet finetune_loconet_camera_loss(const LocoNet& init, const std::vector<LocoNetSample>& samples,
                                     const std::vector<CameraLossPair>& pairs,
                                     const CameraLossOptions& options,
                                     const std::function<void(int, double)>& progress = {});

}  // namespace csrd
