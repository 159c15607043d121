// Numerical gradient check of the LocoNet network and loss, determinism, Adam.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>

#include "core/error.h"
#include "core/geometry.h"
#include "core/json_io.h"
#include "pipeline/loconet.h"
#include "pipeline/mlp.h"

namespace csrd {
namespace {

MatX random_matrix(int r, int c, uint64_t seed) {
  Rng rng(seed);
  MatX m(r, c);
  for (int j = 0; j < c; ++j)
    for (int i = 0; i < r; ++i) m(i, j) = rng.normal();
  return m;
}

// Loss of a fixed batch with dropout masks drawn from the same seed every time, so the
// function is deterministic and finite differences are valid.
double batch_loss(ResidualMlp& net, const MatX& in, const MatX& target, MatX* grad_in) {
  Rng rng(77);
  net.zero_grad();
  const MatX out = net.forward(in, true, rng);
  MatX g;
  const double loss = loconet_loss(out, target, &g);
  const MatX gi = net.backward(g);
  if (grad_in) *grad_in = gi;
  return loss;
}

TEST(Mlp, NumericalGradientMatchesBackward) {
  MlpConfig c;
  c.input = kLocoNetInputs;
  c.hidden = 16;
  c.output = kLocoNetOutputs;
  c.stages = 1;
  c.dropout = 0.2;
  ResidualMlp net(c, 5);
  const MatX in = random_matrix(c.input, 7, 1);
  MatX target = 0.3 * random_matrix(c.output, 7, 2);
  MatX grad_in;
  batch_loss(net, in, target, &grad_in);
  // Copy the analytic gradients before the finite differences overwrite them.
  std::vector<ParamRef> params = net.params(false);
  std::vector<VecX> analytic;
  for (const auto& p : params) analytic.push_back(Eigen::Map<VecX>(p.grad, p.size()));
  const double h = 1e-6;
  int checked = 0;
  for (size_t k = 0; k < params.size(); ++k) {
    for (int e = 0; e < params[k].size(); e += std::max(1, params[k].size() / 13)) {
      double& w = params[k].value[e];
      const double w0 = w;
      w = w0 + h;
      const double lp = batch_loss(net, in, target, nullptr);
      w = w0 - h;
      const double lm = batch_loss(net, in, target, nullptr);
      w = w0;
      const double num = (lp - lm) / (2 * h);
      EXPECT_NEAR(num, analytic[k](e), 1e-6 + 1e-4 * std::abs(num))
          << params[k].name << "[" << e << "]";
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
  // And the gradient of the input.
  MatX in2 = in;
  for (int e = 0; e < in.size(); e += 11) {
    in2(e) = in(e) + h;
    const double lp = batch_loss(net, in2, target, nullptr);
    in2(e) = in(e)-h;
    const double lm = batch_loss(net, in2, target, nullptr);
    in2(e) = in(e);
    EXPECT_NEAR((lp - lm) / (2 * h), grad_in(e), 1e-6 + 1e-4 * std::abs(grad_in(e)));
  }
}

TEST(Mlp, BrokenBackwardWouldBeCaught) {
  // The check above can fail: a wrong gradient (scaled) is far from the numerical one.
  MlpConfig c;
  c.input = 3;
  c.hidden = 4;
  c.output = kLocoNetOutputs;
  c.dropout = 0;
  ResidualMlp net(c, 3);
  const MatX in = random_matrix(3, 5, 9), target = random_matrix(4, 5, 10);
  batch_loss(net, in, target, nullptr);
  auto p = net.params(false)[0];
  const double analytic = p.grad[0] * 1.5;
  const double h = 1e-6, w0 = p.value[0];
  p.value[0] = w0 + h;
  const double lp = batch_loss(net, in, target, nullptr);
  p.value[0] = w0 - h;
  const double lm = batch_loss(net, in, target, nullptr);
  EXPECT_GT(std::abs((lp - lm) / (2 * h) - analytic), 1e-5);
}

std::vector<LocoNetSample> toy_samples(int n) {
  // A learnable toy mapping: keypoint offsets encode x and y linearly.
  Rng rng(4);
  std::vector<LocoNetSample> s;
  for (int i = 0; i < n; ++i) {
    LocoNetSample t;
    t.input = VecX::Zero(kLocoNetInputs);
    const double x = rng.uniform(2, 15), y = rng.uniform(-5, 5), yaw = rng.uniform(-180, 180);
    for (int j = 0; j < 17; ++j) {
      t.input(2 * j) = y / x + 0.01 * j;
      t.input(2 * j + 1) = 3.0 / x + 0.02 * j + 0.1 * std::cos(yaw * kPi / 180) * (j % 2);
      t.input(34 + j) = 1;
    }
    t.input(0) += 0.2 * std::sin(yaw * kPi / 180);
    t.target = {x, y, yaw};
    s.push_back(t);
  }
  return s;
}

// A 6 -> 3 net of two residual stages whose batch-norm running statistics have moved away
// from their initial values (three training-mode passes), so inference has them to apply.
ResidualMlp net_with_running_stats(int hidden, Rng& rng) {
  MlpConfig c;
  c.input = 6;
  c.hidden = hidden;
  c.output = 3;
  c.stages = 2;
  ResidualMlp net(c, 5);
  for (int i = 0; i < 3; ++i) net.forward(random_matrix(c.input, 8, 20 + i), true, rng);
  return net;
}

// forward_eval (const, no copy) must give the very bits of forward(train = false).
TEST(Mlp, ForwardEvalMatchesInferenceForward) {
  Rng rng(9);
  const ResidualMlp net = net_with_running_stats(16, rng);
  const MatX in = random_matrix(net.config().input, 5, 30);
  const MatX expected = ResidualMlp(net).forward(in, false, rng);
  const MatX got = net.forward_eval(in);
  ASSERT_EQ(got.rows(), expected.rows());
  ASSERT_EQ(got.cols(), expected.cols());
  EXPECT_EQ((got - expected).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GT(expected.cwiseAbs().maxCoeff(), 0.0);
}

// The float32 inference with every BatchNorm folded in computes what forward_eval does, to
// float precision, and the shipped LocoNet predicts with it.
TEST(Mlp, FrozenFloatInferenceMatchesForwardEval) {
  Rng rng(9);
  const ResidualMlp net = net_with_running_stats(32, rng);
  const MatX in = random_matrix(net.config().input, 7, 30);
  const MatX expected = net.forward_eval(in);
  const MatX got = FrozenMlp(net).forward(in);
  ASSERT_EQ(got.rows(), expected.rows());
  ASSERT_EQ(got.cols(), expected.cols());
  const double scale = expected.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 0.0);
  EXPECT_LT((got - expected).cwiseAbs().maxCoeff(), 1e-5 * scale);
  EXPECT_GT((got - expected).cwiseAbs().maxCoeff(), 0.0);  // float, not the double path

  const LocoNet shipped = LocoNet::load(default_loconet_path("csrd2"));
  MatX encoded = random_matrix(kLocoNetInputs, 9, 31);
  const MatX double_out = shipped.net_const().forward_eval(encoded);
  const MatX float_out = shipped.forward(encoded);
  EXPECT_LT((float_out - double_out).cwiseAbs().maxCoeff(),
            1e-4 * double_out.cwiseAbs().maxCoeff());
  EXPECT_EQ((float_out - FrozenMlp(shipped.net_const()).forward(encoded)).cwiseAbs().maxCoeff(),
            0.0);
}

TEST(LocoNet, TrainingIsDeterministicAndLearns) {
  const auto samples = toy_samples(300);
  LocoNetTrainOptions o;
  o.net.hidden = 32;
  o.epochs = 30;
  o.batch = 64;
  o.lr = 3e-3;
  const LocoNet a = train_loconet(samples, o);
  const LocoNet b = train_loconet(samples, o);
  const auto pa = a.predict({}, AssumedPinhole::for_image(10, 10));
  EXPECT_TRUE(pa.empty());
  const LocoNetEval ea = evaluate_loconet(a, samples), eb = evaluate_loconet(b, samples);
  EXPECT_EQ(ea.pos_mean_m, eb.pos_mean_m);  // bit-identical runs
  EXPECT_EQ(ea.yaw_mean_deg, eb.yaw_mean_deg);
  LocoNetTrainOptions untrained = o;
  untrained.epochs = 0;
  EXPECT_LT(ea.pos_mean_m,
            0.5 * evaluate_loconet(train_loconet(samples, untrained), samples).pos_mean_m);
  o.seed = 2;
  EXPECT_NE(evaluate_loconet(train_loconet(samples, o), samples).pos_mean_m, ea.pos_mean_m);
}

// Targets placed 0.4 m short of each prediction along its ray, and 0.1 m to its left on
// every other sample: the ray bands report exactly that split.
TEST(LocoNet, RayErrorBandsSplitAlongAndAcrossTheRay) {
  MlpConfig c;
  c.hidden = 8;
  const LocoNet net(c, 4);
  std::vector<LocoNetSample> samples = toy_samples(200);
  const MatX in = [&] {
    MatX m(kLocoNetInputs, samples.size());
    for (size_t i = 0; i < samples.size(); ++i) m.col(i) = samples[i].input;
    return m;
  }();
  const MatX out = net.forward(in);  // the inference evaluate_loconet runs
  for (size_t i = 0; i < samples.size(); ++i) {
    BevPoint p = net.decode(out.col(i), in.col(i));
    const double d = std::hypot(p.x, p.y);
    ASSERT_GT(d, 0.5);
    const double ux = p.x / d, uy = p.y / d, side = i % 2 ? 0.1 : 0.0;
    samples[i].target = {p.x - 0.4 * ux - side * uy, p.y - 0.4 * uy + side * ux, p.yaw_deg};
  }
  const LocoNetEval e = evaluate_loconet(net, samples);
  int counted = 0;
  for (const LocoNetRayErrorBand& b : e.ray_bands) {
    counted += b.count;
    if (b.count == 0) continue;
    EXPECT_NEAR(b.along_mean_m, 0.4, 0.02);  // the target's ray differs slightly from p's
    EXPECT_LT(b.along_sigma_m, 0.02);
    EXPECT_NEAR(b.cross_mean_m, -0.05, 0.02);
    EXPECT_NEAR(b.yaw_mean_deg, 0.0, 1e-9);  // the targets keep the predicted yaw
  }
  EXPECT_EQ(counted, 200);
}

TEST(LocoNet, WeightFileRoundTrip) {
  MlpConfig c;
  c.hidden = 8;
  LocoNet net(c, 3);
  net.info()["note"] = "test";
  const auto path = std::filesystem::temp_directory_path() / "csrd_loconet_test.bin";
  net.save(path);
  const LocoNet back = LocoNet::load(path);
  EXPECT_EQ(back.info_const()["note"], "test");
  const MatX in = random_matrix(kLocoNetInputs, 3, 8);
  const MatX d = net.net_const().forward_eval(in) - back.net_const().forward_eval(in);
  EXPECT_LT(d.cwiseAbs().maxCoeff(), 1e-5);  // float32 storage
  // A truncated file is a clear error.
  const std::string bytes = read_file_bytes(path);
  write_file_atomic(path, bytes.substr(0, bytes.size() - 10));
  EXPECT_THROW(LocoNet::load(path), InputError);
  std::filesystem::remove(path);
}

TEST(Mlp, ParamCountMatchesTheListedParameters) {
  for (const MlpConfig c :
       {MlpConfig{51, 8, 4, 1, 0.2}, MlpConfig{7, 3, 2, 0, 0.0}, MlpConfig{51, 16, 4, 3, 0.1}})
    for (const bool stats : {false, true}) {
      ResidualMlp net(c, 1);
      size_t n = 0;
      for (const ParamRef& p : net.params(stats)) n += static_cast<size_t>(p.rows) * p.cols;
      EXPECT_EQ(ResidualMlp::param_count(c, stats), n) << c.hidden << " " << c.stages;
    }
}

// A weight file's header is checked against its bytes before the network is built: a
// header asking for a huge network is an input error, not an allocation.
TEST(LocoNet, WeightFileHeaderIsCheckedBeforeAllocating) {
  MlpConfig c;
  c.hidden = 8;
  const auto path = std::filesystem::temp_directory_path() /
                    ("csrd_loconet_header_" + std::to_string(getpid()) + ".bin");
  LocoNet(c, 3).save(path);
  const std::string bytes = read_file_bytes(path);
  std::filesystem::remove(path);
  auto with = [&](const std::string& from, const std::string& to) {
    std::string b = bytes;
    const size_t at = b.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return b.replace(at, from.size(), to);
  };
  auto message = [&](const std::string& b) {
    try {
      LocoNet::from_bytes(b, "w.bin");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NO_THROW(LocoNet::from_bytes(bytes, "w.bin"));
  EXPECT_NE(message(with("\"hidden\":8", "\"hidden\":100000000")).find("out of range"),
            std::string::npos);
  EXPECT_NE(message(with("\"hidden\":8", "\"hidden\":4096")).find("bytes of tensors"),
            std::string::npos);
  EXPECT_NE(message(with("\"stages\":1", "\"stages\":-3")).find("out of range"), std::string::npos);
  EXPECT_NE(message(with("\"dropout\":0.2", "\"dropout\":1.5")).find("[0, 1)"), std::string::npos);
  EXPECT_NE(message(bytes + "x").find("bytes of tensors"), std::string::npos);
  // The input block's tensors: weight, bias, bn weight, bn bias, running mean, running
  // variance. Make the first running variance negative.
  const size_t header_end = bytes.find('\n', bytes.find('\n') + 1) + 1;
  std::string negative = bytes;
  const size_t first_var =
      header_end + 4 * (static_cast<size_t>(c.hidden) * kLocoNetInputs + 4 * c.hidden);
  const float minus_one = -1.0f;
  std::memcpy(&negative[first_var], &minus_one, 4);
  EXPECT_NE(message(negative).find("negative running variance"), std::string::npos);
}

TEST(LocoNet, EncodingNormalisesAndMasksMissingJoints) {
  Detection d;
  for (int j = 0; j < 17; ++j) d.keypoints[j] = {512.0 + j, 384.0 + 2 * j, 0.9};
  d.keypoints[kLeftWrist].conf = 0;   // missing
  d.keypoints[kLeftEar].conf = 0.3;   // guessed behind the head
  d.keypoints[kRightEar].conf = 1.7;  // a detector's score above 1
  const AssumedPinhole k = AssumedPinhole::for_image(1024, 768);
  EXPECT_NEAR(k.fx, 1024 * 5.7 / 7.2, 1e-9);
  EXPECT_NEAR(k.fy, 768 * 5.7 / 5.4, 1e-9);
  const VecX in = encode_keypoints(d, k);
  ASSERT_EQ(in.size(), 51);
  EXPECT_NEAR(in(2 * kNose), 0.0, 1e-12);  // at the principal point
  EXPECT_NEAR(in(2 * kRightWrist), 10.0 * kRightWrist / k.fx, 1e-12);
  EXPECT_NEAR(in(2 * kRightWrist + 1), 10.0 * 2 * kRightWrist / k.fy, 1e-12);
  EXPECT_EQ(in(2 * kLeftWrist), 0.0);
  EXPECT_EQ(in(34 + kLeftWrist), 0.0);
  EXPECT_EQ(in(34 + kNose), 1.0);  // present at (0, 0): told apart from missing by the mask
  for (int j = 0; j < kNumCocoJoints; ++j) EXPECT_EQ(in(34 + j), j == kLeftWrist ? 0.0 : 1.0);
  // The confidences instead: the same positions, each joint's confidence clamped to 1.
  const VecX confidence = encode_keypoints(d, k, KeypointInput::kConfidence);
  EXPECT_EQ(confidence.head(34), in.head(34));
  EXPECT_EQ(confidence(34 + kNose), 0.9);
  EXPECT_EQ(confidence(34 + kLeftWrist), 0.0);
  EXPECT_EQ(confidence(34 + kLeftEar), 0.3);
  EXPECT_EQ(confidence(34 + kRightEar), 1.0);
  // Same image content scaled to 512x384 gives the same encoding.
  Detection half = d;
  for (auto& kp : half.keypoints) kp.u *= 0.5, kp.v *= 0.5;
  EXPECT_LT((encode_keypoints(half, AssumedPinhole::for_image(512, 384)) - in).norm(), 1e-12);
}

}  // namespace
}  // namespace csrd

namespace csrd {
namespace {

Detection detection_at(double u0, double v0) {
  Detection d;
  for (int j = 0; j < kNumCocoJoints; ++j) {
    d.keypoints[j].u = u0 + (j % 2 ? 7.0 : -5.0) + j;
    d.keypoints[j].v = v0 + 9.0 * j;
    d.keypoints[j].conf = j == kLeftWrist ? 0.0 : 0.9;  // one joint missing
  }
  return d;
}

TEST(LocoNet, RayBearingFollowsThePixel) {
  const AssumedPinhole k = AssumedPinhole::for_image(1024, 768);
  EXPECT_NEAR(ray_bearing_deg(VecX::Zero(kLocoNetInputs)), 0.0, 1e-12);
  Detection centred;
  for (auto& kp : centred.keypoints) kp = {k.cx, k.cy, 0.9};
  EXPECT_NEAR(ray_bearing_deg(encode_keypoints(centred, k)), 0.0, 1e-9);
  // The body's shoulders and hips at u = cx + fx: 45 degrees to the right (negative yaw).
  Detection right = centred;
  for (int j : {kLeftShoulder, kRightShoulder, kLeftHip, kRightHip})
    right.keypoints[j].u = k.cx + k.fx;
  right.keypoints[kNose].u = k.cx;  // ignored while shoulders or hips exist
  EXPECT_NEAR(ray_bearing_deg(encode_keypoints(right, k)), -45.0, 1e-9);
}

TEST(LocoNet, RayFrameRoundTripAndMirrorIsAnInvolution) {
  const BevPoint p{7.0, -2.5, 100.0};
  const BevPoint r = to_ray_frame(p, 30.0);
  EXPECT_NEAR(std::hypot(r.x, r.y), std::hypot(p.x, p.y), 1e-12);
  EXPECT_NEAR(r.yaw_deg, 70.0, 1e-12);
  const BevPoint back = from_ray_frame(r, 30.0);
  EXPECT_NEAR(back.x, p.x, 1e-12);
  EXPECT_NEAR(back.y, p.y, 1e-12);
  EXPECT_NEAR(back.yaw_deg, p.yaw_deg, 1e-12);

  const AssumedPinhole k = AssumedPinhole::for_image(1024, 768);
  LocoNetSample s{encode_keypoints(detection_at(700, 300), k), {9.0, -3.0, 40.0}};
  const LocoNetSample m = mirrored(s);
  EXPECT_NEAR(m.target.y, 3.0, 1e-12);
  EXPECT_NEAR(m.target.yaw_deg, -40.0, 1e-12);
  // The mirrored left shoulder is the original right one, at -u; the missing left
  // wrist becomes a missing right wrist.
  EXPECT_NEAR(m.input(2 * kLeftShoulder), -s.input(2 * kRightShoulder), 1e-12);
  EXPECT_NEAR(m.input(2 * kLeftShoulder + 1), s.input(2 * kRightShoulder + 1), 1e-12);
  EXPECT_EQ(m.input(2 * kNumCocoJoints + kRightWrist), 0.0);
  EXPECT_EQ(m.input(2 * kNumCocoJoints + kLeftWrist), 1.0);
  EXPECT_NEAR(ray_bearing_deg(m.input), -ray_bearing_deg(s.input), 1e-12);
  const LocoNetSample mm = mirrored(m);
  EXPECT_TRUE(mm.input.isApprox(s.input));
  EXPECT_NEAR(mm.target.yaw_deg, s.target.yaw_deg, 1e-12);
}

TEST(LocoNet, WeightFileRecordsTheOutputFrame) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("csrd_loconet_frame_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  MlpConfig c;
  c.hidden = 8;
  for (LocoNetFrame f : {LocoNetFrame::kEgo, LocoNetFrame::kRay}) {
    LocoNet(c, 3, f).save(dir / "w.bin");
    EXPECT_EQ(LocoNet::load(dir / "w.bin").frame(), f);
  }
  std::filesystem::remove_all(dir);
}

// The keypoint input round-trips; a file without it (written before the option) reads a
// 0/1 mask, so its predictions are what they were; an unknown value is refused.
TEST(LocoNet, WeightFileRecordsTheKeypointInput) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("csrd_loconet_input_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  MlpConfig c;
  c.hidden = 8;
  for (KeypointInput input : {KeypointInput::kMask, KeypointInput::kConfidence}) {
    LocoNet(c, 3, LocoNetFrame::kRay, input).save(dir / "w.bin");
    EXPECT_EQ(LocoNet::load(dir / "w.bin").keypoint_input(), input);
  }
  const std::string bytes = read_file_bytes(dir / "w.bin");
  const std::string field = "\"keypoint_input\":\"confidence\",";
  ASSERT_NE(bytes.find(field), std::string::npos);
  std::string old = bytes;
  old.erase(old.find(field), field.size());
  const LocoNet confidence = LocoNet::from_bytes(bytes, "new.bin");
  const LocoNet mask = LocoNet::from_bytes(old, "old.bin");
  EXPECT_EQ(mask.keypoint_input(), KeypointInput::kMask);
  Detection d = detection_at(600, 300);
  for (int j : {kNose, kLeftEye, kRightEye}) d.keypoints[j].conf = 0.2;
  const AssumedPinhole k = AssumedPinhole::for_image(1024, 768);
  const BevPoint a = confidence.predict({d}, k)[0], b = mask.predict({d}, k)[0];
  EXPECT_GT(std::abs(a.x - b.x) + std::abs(a.y - b.y), 1e-6) << "the same weights, two encodings";
  const BevPoint by_hand =
      mask.decode(mask.forward(encode_keypoints(d, k, KeypointInput::kMask)).col(0),
                  encode_keypoints(d, k, KeypointInput::kMask));
  EXPECT_EQ(b.x, by_hand.x);
  EXPECT_EQ(b.y, by_hand.y);
  std::string bad = bytes;
  bad.replace(bad.find(field), field.size(), "\"keypoint_input\":\"scores\",");
  try {
    LocoNet::from_bytes(bad, "bad.bin");
    ADD_FAILURE() << "an unknown keypoint input was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("keypoint_input"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace csrd
