// Camera-loss fine-tuning of LocoNet (paper Eq. 4): the analytic gradient through
// pose_from_pair and the ray-frame decode, the pairing, and that fine-tuning lowers the
// single-pair camera error deterministically.
#include <gtest/gtest.h>

#include <cmath>

#include "core/geometry.h"
#include "pipeline/camera_loss_training.h"

namespace csrd {
namespace {

// An encoded input whose torso joints sit at normalised u = `u` (bearing atan(-u/10)).
VecX input_at(double u) {
  VecX in = VecX::Zero(kLocoNetInputs);
  for (int j = 0; j < kNumCocoJoints; ++j) {
    in(2 * j) = u + 0.01 * j;
    in(2 * j + 1) = 0.5;
    in(2 * kNumCocoJoints + j) = 1;
  }
  return in;
}

// The network output that decodes to `p_in_ego` for `in`.
VecX output_for(const BevPoint& p_in_ego, const VecX& in) {
  return loconet_target({to_ray_frame(p_in_ego, ray_bearing_deg(in))}).col(0);
}

TEST(CameraLoss, ZeroAtTheTruthAndEqualToSamsLoss) {
  const BevPoint ref{6.0, 1.5, 120.0}, unr{4.0, -2.0, -35.0};
  const VecX in_ref = input_at(1.3), in_unr = input_at(-2.1);
  const RelativePose truth = pose_from_pair(ref, unr);
  EXPECT_NEAR(camera_pair_loss(output_for(ref, in_ref), in_ref, output_for(unr, in_unr), in_unr,
                               LocoNetFrame::kRay, truth, 1.0, nullptr, nullptr),
              0.0, 1e-9);
  // Off the truth it is SAM's camera_loss of the single candidate.
  const BevPoint ref_off{6.4, 1.1, 131.0};
  const double expected = camera_loss({pose_from_pair(ref_off, unr)}, truth);
  EXPECT_NEAR(camera_pair_loss(output_for(ref_off, in_ref), in_ref, output_for(unr, in_unr), in_unr,
                               LocoNetFrame::kRay, truth, 1.0, nullptr, nullptr),
              expected, 1e-9);
  EXPECT_GT(expected, 0.3);
}

TEST(CameraLoss, NumericalGradientMatchesAnalytic) {
  const VecX in_ref = input_at(1.3), in_unr = input_at(-2.1);
  const RelativePose truth{3.0, -4.0, 150.0};
  for (LocoNetFrame frame : {LocoNetFrame::kRay, LocoNetFrame::kEgo}) {
    // Raw outputs off the unit circle, as a network gives them.
    VecX out_ref(4), out_unr(4);
    out_ref << 0.61, 0.12, 0.4, -0.7;
    out_unr << 0.35, -0.22, -0.9, 0.3;
    VecX g_ref, g_unr;
    camera_pair_loss(out_ref, in_ref, out_unr, in_unr, frame, truth, 0.7, &g_ref, &g_unr);
    const double h = 1e-6;
    for (int k = 0; k < 8; ++k) {
      VecX& o = k < 4 ? out_ref : out_unr;
      const int r = k % 4;
      const double o0 = o(r);
      o(r) = o0 + h;
      const double lp =
          camera_pair_loss(out_ref, in_ref, out_unr, in_unr, frame, truth, 0.7, nullptr, nullptr);
      o(r) = o0 - h;
      const double lm =
          camera_pair_loss(out_ref, in_ref, out_unr, in_unr, frame, truth, 0.7, nullptr, nullptr);
      o(r) = o0;
      const double analytic = k < 4 ? g_ref(r) : g_unr(r);
      EXPECT_NEAR(analytic, (lp - lm) / (2 * h), 1e-5) << "output " << k;
    }
    EXPECT_GT(g_ref.norm(), 0.1);
  }
}

TEST(CameraLoss, PairsAreSameSubjectAcrossViewsInBothOrders) {
  std::vector<TrainingSample> s(5);
  s[0] = {1, 1, 0, 7, {}};
  s[1] = {1, 2, 0, 7, {}};
  s[2] = {1, 1, 1, 8, {}};  // subject 8 seen once
  s[3] = {2, 1, 0, 7, {}};  // same subject in another frame: not a pair with frame 1
  s[4] = {1, 3, 4, 7, {}};
  const auto pairs = camera_loss_pairs(s);
  ASSERT_EQ(pairs.size(), 6u);  // {0, 1, 4} of frame 1, ordered pairs
  for (const auto& p : pairs) {
    EXPECT_EQ(s[p.ref].frame, s[p.unr].frame);
    EXPECT_EQ(s[p.ref].subject_id, s[p.unr].subject_id);
    EXPECT_NE(s[p.ref].view, s[p.unr].view);
  }
  EXPECT_EQ(pairs.front().ref, 0);
  EXPECT_EQ(pairs.front().unr, 1);
}

// Two cameras see the same subjects; the input encodes the ego point (learnable), and
// a short pre-training leaves the net inaccurate.
struct ToyPairs {
  std::vector<LocoNetSample> samples;
  std::vector<CameraLossPair> pairs;
};

ToyPairs toy_pairs(int frames) {
  Rng rng(12);
  ToyPairs t;
  for (int f = 0; f < frames; ++f) {
    const Pose2 cam_a{Vec2(rng.uniform(-3, 3), rng.uniform(-3, 3)), rng.uniform(-180, 180)};
    const Pose2 cam_b{Vec2(rng.uniform(-3, 3), rng.uniform(-3, 3)), rng.uniform(-180, 180)};
    for (int i = 0; i < 3; ++i) {
      const Vec2 p(rng.uniform(-8, 8), rng.uniform(-8, 8));
      const double yaw = rng.uniform(-180, 180);
      const int first = static_cast<int>(t.samples.size());
      for (const Pose2& cam : {cam_a, cam_b}) {
        const Vec2 q = point_in_ego(cam, p);
        LocoNetSample s;
        s.target = {q.x(), q.y(), yaw_in_ego_deg(cam, yaw)};
        s.input = VecX::Zero(kLocoNetInputs);
        for (int j = 0; j < kNumCocoJoints; ++j) {
          s.input(2 * j) = 0.1 * q.y() + 0.01 * j;
          s.input(2 * j + 1) = 0.1 * q.x() + std::sin(deg_to_rad(s.target.yaw_deg)) * (j % 2);
          s.input(2 * kNumCocoJoints + j) = 1;
        }
        s.input(1) += std::cos(deg_to_rad(s.target.yaw_deg));
        t.samples.push_back(s);
      }
      t.pairs.push_back({first, first + 1});
      t.pairs.push_back({first + 1, first});
    }
  }
  return t;
}

TEST(CameraLoss, FineTuningLowersThePairErrorDeterministically) {
  const ToyPairs toy = toy_pairs(120);
  LocoNetTrainOptions pre;
  pre.net.hidden = 32;
  pre.net.dropout = 0.0;  // a 32-wide toy net is too narrow for dropout 0.2
  pre.epochs = 8;
  pre.batch = 64;
  pre.lr = 3e-3;
  pre.frame = LocoNetFrame::kEgo;
  pre.mirror = false;
  const LocoNet init = train_loconet(toy.samples, pre);
  const CameraPairEval before = evaluate_camera_pairs(init, toy.samples, toy.pairs);
  CameraLossOptions o;
  o.epochs = 30;
  o.batch_pairs = 32;
  o.lr = 2e-3;
  o.mirror = false;  // the toy encoding is not left-right symmetric
  const LocoNet a = finetune_loconet_camera_loss(init, toy.samples, toy.pairs, o);
  const LocoNet b = finetune_loconet_camera_loss(init, toy.samples, toy.pairs, o);
  const CameraPairEval ea = evaluate_camera_pairs(a, toy.samples, toy.pairs);
  const CameraPairEval eb = evaluate_camera_pairs(b, toy.samples, toy.pairs);
  EXPECT_EQ(ea.loss_mean, eb.loss_mean);  // bit-identical runs
  EXPECT_LT(ea.loss_mean, 0.8 * before.loss_mean);
  EXPECT_LT(ea.pos_mean_m, before.pos_mean_m);
  // A yaw weight of 0 (the paper's "w/o GT δθ") trains a different net.
  o.yaw_weight = 0;
  EXPECT_NE(evaluate_camera_pairs(finetune_loconet_camera_loss(init, toy.samples, toy.pairs, o),
                                  toy.samples, toy.pairs)
                .loss_mean,
            ea.loss_mean);
}

}  // namespace
}  // namespace csrd
