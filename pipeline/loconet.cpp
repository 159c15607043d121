#include "pipeline/loconet.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <numeric>

#include "core/coco.h"
#include "core/error.h"
#include "core/geometry.h"

namespace csrd {

AssumedPinhole AssumedPinhole::for_image(int width, int height) {
  AssumedPinhole k;
  k.fx = width * 5.7 / 7.2;
  k.fy = height * 5.7 / 5.4;
  k.cx = width / 2.0;
  k.cy = height / 2.0;
  return k;
}

VecX encode_keypoints(const Detection& detection, const AssumedPinhole& pinhole,
                      KeypointInput input) {
  VecX in = VecX::Zero(kLocoNetInputs);
  for (int j = 0; j < kNumCocoJoints; ++j) {
    const DetectedKeypoint& kp = detection.keypoints[j];
    if (!(kp.conf > 0.0)) continue;  // missing: zeros and mask 0
    in(2 * j) = 10.0 * (kp.u - pinhole.cx) / pinhole.fx;
    in(2 * j + 1) = 10.0 * (kp.v - pinhole.cy) / pinhole.fy;
    in(2 * kNumCocoJoints + j) = input == KeypointInput::kMask ? 1.0 : std::min(1.0, kp.conf);
  }
  return in;
}

double ray_bearing_deg(const Eigen::Ref<const Eigen::VectorXd>& in) {
  auto present = [&](int j) { return in(2 * kNumCocoJoints + j) > 0.0; };
  const bool torso =
      present(kLeftShoulder) || present(kRightShoulder) || present(kLeftHip) || present(kRightHip);
  double sum = 0;  // of 10 (u - cx) / fx
  int n = 0;
  for (int j = 0; j < kNumCocoJoints; ++j) {
    const bool torso_joint =
        j == kLeftShoulder || j == kRightShoulder || j == kLeftHip || j == kRightHip;
    if (present(j) && (torso_joint || !torso)) sum += in(2 * j), ++n;
  }
  if (n == 0) return 0.0;
  // Image u grows to the right, the ego frame's y to the left.
  return rad_to_deg(std::atan(-sum / n / 10.0));
}

BevPoint from_ray_frame(const BevPoint& p, double bearing_deg) {
  const double c = std::cos(deg_to_rad(bearing_deg)), s = std::sin(deg_to_rad(bearing_deg));
  return {c * p.x - s * p.y, s * p.x + c * p.y, wrap_deg(p.yaw_deg + bearing_deg)};
}

BevPoint to_ray_frame(const BevPoint& p, double bearing_deg) {
  return from_ray_frame(p, -bearing_deg);
}

BevPoint target_in_output_frame(const LocoNetSample& sample, LocoNetFrame frame) {
  return frame == LocoNetFrame::kRay ? to_ray_frame(sample.target, ray_bearing_deg(sample.input))
                                     : sample.target;
}

LocoNetSample mirrored(const LocoNetSample& sample) {
  LocoNetSample m;
  m.input = VecX::Zero(kLocoNetInputs);
  for (int j = 0; j < kNumCocoJoints; ++j) {
    const int k = mirror_coco_joint(j);
    m.input(2 * k) = -sample.input(2 * j);
    m.input(2 * k + 1) = sample.input(2 * j + 1);
    m.input(2 * kNumCocoJoints + k) = sample.input(2 * kNumCocoJoints + j);
  }
  m.target = {sample.target.x, -sample.target.y, wrap_deg(-sample.target.yaw_deg)};
  return m;
}

namespace {
constexpr double kHuberDelta = 0.1;  // scaled units: 1 m
}

double loconet_loss(const MatX& out, const MatX& target, MatX* grad) {
  const double n = static_cast<double>(out.cols());
  const MatX diff = out - target;
  double loss = 0;
  if (grad) grad->resize(out.rows(), out.cols());
  for (int c = 0; c < out.cols(); ++c) {
    for (int r = 0; r < 2; ++r) {
      const double d = diff(r, c), a = std::abs(d);
      if (a <= kHuberDelta) {
        loss += 0.5 * d * d / kHuberDelta;
        if (grad) (*grad)(r, c) = d / kHuberDelta / n;
      } else {
        loss += a - 0.5 * kHuberDelta;
        if (grad) (*grad)(r, c) = (d > 0 ? 1.0 : -1.0) / n;
      }
    }
    for (int r = 2; r < 4; ++r) {
      loss += 0.5 * diff(r, c) * diff(r, c);
      if (grad) (*grad)(r, c) = diff(r, c) / n;
    }
  }
  return loss / n;
}

MatX loconet_target(const std::vector<BevPoint>& points) {
  MatX t(kLocoNetOutputs, points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    t(0, i) = points[i].x / kLocoNetPositionScaleM;
    t(1, i) = points[i].y / kLocoNetPositionScaleM;
    t(2, i) = std::sin(deg_to_rad(points[i].yaw_deg));
    t(3, i) = std::cos(deg_to_rad(points[i].yaw_deg));
  }
  return t;
}

BevPoint LocoNet::decode(const Eigen::Ref<const VecX>& out,
                         const Eigen::Ref<const VecX>& input) const {
  BevPoint p;
  p.x = out(0) * kLocoNetPositionScaleM;
  p.y = out(1) * kLocoNetPositionScaleM;
  p.yaw_deg = wrap_deg(rad_to_deg(std::atan2(out(2), out(3))));
  return frame_ == LocoNetFrame::kRay ? from_ray_frame(p, ray_bearing_deg(input)) : p;
}

std::vector<BevPoint> LocoNet::predict(const std::vector<Detection>& detections,
                                       const AssumedPinhole& pinhole) const {
  std::vector<BevPoint> points;
  if (detections.empty()) return points;
  MatX in(kLocoNetInputs, detections.size());
  for (size_t i = 0; i < detections.size(); ++i)
    in.col(i) = encode_keypoints(detections[i], pinhole, input_);
  const MatX out = forward(in);
  for (int i = 0; i < out.cols(); ++i) points.push_back(decode(out.col(i), in.col(i)));
  return points;
}

MatX LocoNet::forward(const MatX& input) const {
  return frozen_ ? frozen_->forward(input) : FrozenMlp(net_).forward(input);
}

// ---- weight file -------------------------------------------------------------------

namespace {
constexpr const char* kMagic = "csrd-mlp 1";
}

void LocoNet::save(const std::filesystem::path& path) const {
  ResidualMlp copy = net_;
  const std::vector<ParamRef> params = copy.params(true);
  Json header;
  header["kind"] = "loconet";
  const MlpConfig& c = net_.config();
  header["config"] = {{"input", c.input},
                      {"hidden", c.hidden},
                      {"output", c.output},
                      {"stages", c.stages},
                      {"dropout", c.dropout}};
  header["input_encoding"] =
      std::string("17 x (10(u-cx)/fx, 10(v-cy)/fy) interleaved, 0 when conf == 0; then 17 x ") +
      (input_ == KeypointInput::kMask ? "(1 when conf > 0, else 0)" : "min(conf, 1)") +
      "; assumed pinhole fx = W*5.7/7.2, fy = H*5.7/5.4, cx = W/2, cy = H/2";
  header["keypoint_input"] = input_ == KeypointInput::kMask ? "mask" : "confidence";
  header["output_encoding"] =
      frame_ == LocoNetFrame::kRay
          ? "(x/10 m, y/10 m, sin yaw, cos yaw) in the ray frame: the ego BEV frame turned by "
            "the bearing atan(-(u-cx)/fx) of the mean detected shoulder/hip u (else of all "
            "detected joints)"
          : "(x/10 m, y/10 m, sin yaw, cos yaw) in the ego BEV frame";
  header["output_frame"] = frame_ == LocoNetFrame::kRay ? "ray" : "ego";
  header["dtype"] = "float32 little-endian, row-major";
  Json tensors = Json::array();
  for (const auto& p : params) tensors.push_back({{"name", p.name}, {"shape", {p.rows, p.cols}}});
  header["tensors"] = tensors;
  header["info"] = info_;
  std::string bytes = std::string(kMagic) + "\n" + header.dump() + "\n";
  for (const auto& p : params) {
    for (int r = 0; r < p.rows; ++r)
      for (int col = 0; col < p.cols; ++col) {
        const float f = static_cast<float>(p.value[col * p.rows + r]);  // Eigen: column-major
        char b[4];
        std::memcpy(b, &f, 4);  // little-endian hosts only (x86-64, arm64)
        bytes.append(b, 4);
      }
  }
  write_file_atomic(path, bytes);
}

LocoNet LocoNet::load(const std::filesystem::path& path) {
  const std::string file = path.string();
  if (!std::filesystem::exists(path)) throw InputError(file, "", "weight file not found");
  return from_bytes(read_file_bytes(path), file);
}

LocoNet LocoNet::from_bytes(const std::string& bytes, const std::string& file) {
  const size_t l1 = bytes.find('\n');
  if (l1 == std::string::npos || bytes.compare(0, l1, kMagic) != 0)
    throw InputError(file, "", std::string("not a csrd weight file (expected '") + kMagic + "')");
  const size_t l2 = bytes.find('\n', l1 + 1);
  if (l2 == std::string::npos) throw InputError(file, "header", "truncated header");
  const Json header = parse_json_text(bytes.substr(l1 + 1, l2 - l1 - 1), file);
  const JsonView h(header, file);
  h.expect_object();
  if (h.at("kind").as_string() != "loconet")
    throw InputError(file, "/kind", "expected \"loconet\"");
  const JsonView config = h.at("config");
  auto size_field = [&](const char* name, int lo, int hi) {
    const int x = config.at(name).as_int();
    if (x < lo || x > hi)
      config.at(name).fail("out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return x;
  };
  MlpConfig c;
  c.input = size_field("input", 1, 1 << 16);
  c.hidden = size_field("hidden", 1, kMaxMlpHidden);
  c.output = size_field("output", 1, 1 << 16);
  c.stages = size_field("stages", 0, kMaxMlpStages);
  c.dropout = config.at("dropout").as_number();
  if (!(c.dropout >= 0 && c.dropout < 1)) config.at("dropout").fail("expected a number in [0, 1)");
  if (c.input != kLocoNetInputs || c.output != kLocoNetOutputs)
    throw InputError(file, "/config", "input/output sizes do not match this LocoNet encoding");
  // The tensors' size follows from the config; check it against the file before allocating.
  const size_t data_bytes = 4 * ResidualMlp::param_count(c, true);
  if (bytes.size() - (l2 + 1) != data_bytes)
    throw InputError(file, "/config",
                     "the file holds " + std::to_string(bytes.size() - (l2 + 1)) +
                         " bytes of tensors, this config needs " + std::to_string(data_bytes));
  // Files without output_frame predate the ray frame and predict in the ego frame.
  LocoNetFrame frame = LocoNetFrame::kEgo;
  if (h.has("output_frame")) {
    const std::string f = h.at("output_frame").as_string();
    if (f != "ego" && f != "ray") h.at("output_frame").fail("expected \"ego\" or \"ray\"");
    frame = f == "ray" ? LocoNetFrame::kRay : LocoNetFrame::kEgo;
  }
  // Files without keypoint_input predate the confidences and read a 0/1 mask.
  KeypointInput input = KeypointInput::kMask;
  if (h.has("keypoint_input")) {
    const std::string k = h.at("keypoint_input").as_string();
    if (k != "mask" && k != "confidence")
      h.at("keypoint_input").fail("expected \"mask\" or \"confidence\"");
    input = k == "mask" ? KeypointInput::kMask : KeypointInput::kConfidence;
  }
  LocoNet net(c, 0, frame, input);
  if (header.contains("info")) net.info_ = header["info"];
  std::vector<ParamRef> params = net.net_.params(true);
  const JsonView tensors = h.at("tensors");
  tensors.expect_array();
  if (tensors.size() != params.size())
    throw InputError(file, "/tensors", "expected " + std::to_string(params.size()) + " tensors");
  size_t pos = l2 + 1;
  for (size_t k = 0; k < params.size(); ++k) {
    const ParamRef& p = params[k];
    const JsonView t = tensors.at(k);
    const JsonView shape = t.at("shape");
    if (t.at("name").as_string() != p.name || shape.size() != 2 ||
        shape.at(size_t{0}).as_int() != p.rows || shape.at(size_t{1}).as_int() != p.cols)
      throw InputError(file, t.path(), "tensor name or shape differs from " + p.name);
    // A negative running variance would make every prediction NaN.
    const std::string var_suffix = ".running_var";
    const bool variance =
        p.name.size() > var_suffix.size() &&
        p.name.compare(p.name.size() - var_suffix.size(), var_suffix.size(), var_suffix) == 0;
    for (int r = 0; r < p.rows; ++r)
      for (int col = 0; col < p.cols; ++col) {
        float f;
        std::memcpy(&f, bytes.data() + pos, 4);
        pos += 4;
        if (!std::isfinite(f)) throw InputError(file, t.path(), "non-finite weight");
        if (variance && f < 0) throw InputError(file, t.path(), "negative running variance");
        p.value[col * p.rows + r] = f;
      }
  }
  net.frozen_ = std::make_shared<const FrozenMlp>(net.net_);
  return net;
}

std::filesystem::path default_loconet_path(const std::string& preset) {
  std::filesystem::path root = CSRD_DEFAULT_DATA_DIR;
  if (const char* env = std::getenv("CSRD_DATA_DIR"); env && *env) root = env;
  return root / "assets" / "models" / ("loconet_" + preset + ".bin");
}

// ---- training ----------------------------------------------------------------------

LocoNetEval evaluate_loconet(const LocoNet& net, const std::vector<LocoNetSample>& samples) {
  LocoNetEval e;
  e.count = static_cast<int>(samples.size());
  if (samples.empty()) return e;
  MatX in(kLocoNetInputs, samples.size());
  for (size_t i = 0; i < samples.size(); ++i) in.col(i) = samples[i].input;
  const MatX out = net.forward(in);
  std::vector<double> pos, yaw;
  const double band_edges[] = {0, 5, 10, 15, 20, 1e9};
  constexpr int kBands = 5;
  std::vector<double> along[kBands], cross[kBands], band_yaw[kBands];
  for (size_t i = 0; i < samples.size(); ++i) {
    const BevPoint p = net.decode(out.col(i), in.col(i));
    const BevPoint& t = samples[i].target;
    pos.push_back(std::hypot(p.x - t.x, p.y - t.y));
    yaw.push_back(angle_diff_deg(p.yaw_deg, t.yaw_deg));
    const double d = std::hypot(t.x, t.y);
    if (d < 1e-6) continue;
    const double ux = t.x / d, uy = t.y / d;
    const int band =
        static_cast<int>(std::upper_bound(band_edges, band_edges + kBands, d) - band_edges - 1);
    band_yaw[band].push_back(yaw.back());
    along[band].push_back((p.x - t.x) * ux + (p.y - t.y) * uy);
    cross[band].push_back(-(p.x - t.x) * uy + (p.y - t.y) * ux);
  }
  auto mean = [](const std::vector<double>& v) {
    return std::accumulate(v.begin(), v.end(), 0.0) / v.size();
  };
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  e.pos_mean_m = mean(pos);
  e.pos_median_m = median(pos);
  e.yaw_mean_deg = mean(yaw);
  e.yaw_median_deg = median(yaw);
  auto robust_sigma = [&](const std::vector<double>& v) {
    const double m = median(v);
    std::vector<double> dev;
    for (double x : v) dev.push_back(std::abs(x - m));
    return 1.4826 * median(dev);
  };
  for (int b = 0; b < kBands; ++b) {
    LocoNetRayErrorBand band;
    band.min_distance_m = band_edges[b];
    band.max_distance_m = b + 1 < kBands ? band_edges[b + 1] : 0;  // 0 = open
    band.count = static_cast<int>(along[b].size());
    if (band.count > 0) {
      band.along_sigma_m = robust_sigma(along[b]);
      band.cross_sigma_m = robust_sigma(cross[b]);
      band.along_mean_m = mean(along[b]);
      band.cross_mean_m = mean(cross[b]);
      band.yaw_mean_deg = mean(band_yaw[b]);
      band.yaw_median_deg = median(band_yaw[b]);
    }
    e.ray_bands.push_back(band);
  }
  return e;
}

LocoNet train_loconet(const std::vector<LocoNetSample>& given, const LocoNetTrainOptions& o,
                      const std::function<void(int, double)>& progress) {
  CSRD_CHECK(given.size() >= 2, "LocoNet training needs at least 2 samples");
  std::vector<LocoNetSample> samples = given;
  if (o.mirror)
    for (const LocoNetSample& s : given) samples.push_back(mirrored(s));
  // Targets in the network's output frame, once.
  std::vector<BevPoint> targets;
  for (const LocoNetSample& s : samples) targets.push_back(target_in_output_frame(s, o.frame));
  LocoNet net(o.net, hash_keys({o.seed, 0x494e4954ull}), o.frame, o.keypoint_input);
  Rng shuffle_rng = Rng::stream({o.seed, 0x53485546ull});
  Rng dropout_rng = Rng::stream({o.seed, 0x44524f50ull});
  Adam adam(net.net().params(false), o.lr, o.weight_decay);
  std::vector<int> order(samples.size());
  std::iota(order.begin(), order.end(), 0);
  const int n = static_cast<int>(samples.size());
  const int steps_per_epoch = (n + o.batch - 1) / o.batch;
  const int total_steps = steps_per_epoch * o.epochs;
  int step = 0;
  for (int epoch = 0; epoch < o.epochs; ++epoch) {
    for (int i = n - 1; i > 0; --i) std::swap(order[i], order[shuffle_rng.uniform_int(0, i)]);
    double loss_sum = 0;
    for (int start = 0; start < n; start += o.batch) {
      // A last batch of one sample has no batch statistics: fold it into the previous.
      int end = std::min(n, start + o.batch);
      if (n - end == 1) end = n;
      if (end - start < 2) break;
      MatX in(kLocoNetInputs, end - start), target(kLocoNetOutputs, end - start);
      std::vector<BevPoint> t;
      for (int k = start; k < end; ++k) {
        in.col(k - start) = samples[order[k]].input;
        t.push_back(targets[order[k]]);
      }
      target = loconet_target(t);
      const double progress_frac = static_cast<double>(step) / std::max(1, total_steps);
      adam.set_lr(cosine_decay_lr(o.lr, o.lr_final, progress_frac));
      net.net().zero_grad();
      const MatX out = net.net().forward(in, true, dropout_rng);
      MatX grad;
      loss_sum += loconet_loss(out, target, &grad) * (end - start);
      net.net().backward(grad);
      adam.step();
      ++step;
      if (end == n) break;
    }
    if (progress) progress(epoch, loss_sum / n);
  }
  return net;
}

}  // namespace csrd
