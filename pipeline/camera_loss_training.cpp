#include "pipeline/camera_loss_training.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <tuple>

#include "core/error.h"
#include "core/geometry.h"

namespace csrd {

std::vector<CameraLossPair> camera_loss_pairs(const std::vector<TrainingSample>& samples) {
  // (frame, subject) -> sample indices, in sample order.
  std::map<std::pair<int, int>, std::vector<int>> by_subject;
  for (size_t i = 0; i < samples.size(); ++i)
    by_subject[{samples[i].frame, samples[i].subject_id}].push_back(static_cast<int>(i));
  std::vector<CameraLossPair> pairs;
  for (const auto& [key, members] : by_subject)
    for (int a : members)
      for (int b : members)
        if (samples[a].view != samples[b].view) pairs.push_back({a, b});
  std::sort(pairs.begin(), pairs.end(), [](const CameraLossPair& l, const CameraLossPair& r) {
    return std::tie(l.ref, l.unr) < std::tie(r.ref, r.unr);
  });
  return pairs;
}

namespace {

struct DecodedPoint {
  Eigen::Vector2d p;   // ego frame, meters
  double yaw = 0;      // ego frame, radians (not wrapped)
  double bearing = 0;  // radians
};

DecodedPoint decode_rad(const Eigen::Ref<const VecX>& out, const Eigen::Ref<const VecX>& in,
                        LocoNetFrame frame) {
  DecodedPoint d;
  d.bearing = frame == LocoNetFrame::kRay ? deg_to_rad(ray_bearing_deg(in)) : 0.0;
  const double c = std::cos(d.bearing), s = std::sin(d.bearing);
  const double x = out(0) * kLocoNetPositionScaleM, y = out(1) * kLocoNetPositionScaleM;
  d.p = {c * x - s * y, s * x + c * y};
  d.yaw = std::atan2(out(2), out(3)) + d.bearing;
  return d;
}

// d loss / d out from d loss / d (ego position) and d loss / d yaw (radians).
void output_gradient(const Eigen::Ref<const VecX>& out, const DecodedPoint& d,
                     const Eigen::Vector2d& grad_p, double grad_yaw, VecX* grad) {
  const double c = std::cos(d.bearing), s = std::sin(d.bearing);
  // p = R(bearing) · 10 · (o0, o1): the gradient goes back through R(bearing)^T.
  const Eigen::Vector2d g_ray{c * grad_p.x() + s * grad_p.y(), -s * grad_p.x() + c * grad_p.y()};
  const double r2 = std::max(out(2) * out(2) + out(3) * out(3), 1e-12);
  grad->setZero(kLocoNetOutputs);
  (*grad)(0) = kLocoNetPositionScaleM * g_ray.x();
  (*grad)(1) = kLocoNetPositionScaleM * g_ray.y();
  (*grad)(2) = grad_yaw * out(3) / r2;  // d atan2(s, c) / ds = c / (s² + c²)
  (*grad)(3) = -grad_yaw * out(2) / r2;
}

}  // namespace

double camera_pair_loss(const Eigen::Ref<const VecX>& out_ref, const Eigen::Ref<const VecX>& in_ref,
                        const Eigen::Ref<const VecX>& out_unr, const Eigen::Ref<const VecX>& in_unr,
                        LocoNetFrame frame, const RelativePose& truth, double yaw_weight,
                        VecX* grad_ref, VecX* grad_unr) {
  const DecodedPoint a = decode_rad(out_ref, in_ref, frame);
  const DecodedPoint b = decode_rad(out_unr, in_unr, frame);
  const double dtheta = a.yaw - b.yaw;
  const double c = std::cos(dtheta), s = std::sin(dtheta);
  const Eigen::Vector2d rb{c * b.p.x() - s * b.p.y(), s * b.p.x() + c * b.p.y()};
  const Eigen::Vector2d e = a.p - rb - Eigen::Vector2d{truth.x, truth.y};
  const double e_norm = e.norm();
  const double yaw_err = std::remainder(dtheta - deg_to_rad(truth.yaw_deg), 2 * kPi);
  const double loss = e_norm + yaw_weight * std::abs(yaw_err);
  if (grad_ref && grad_unr) {
    // The norm's gradient is undefined at 0; any unit vector is a subgradient, 0 is too.
    const Eigen::Vector2d u =
        e_norm > 1e-12 ? Eigen::Vector2d(e / e_norm) : Eigen::Vector2d::Zero();
    // dR/dθ · p_unr = (−s x − c y, c x − s y) = J · R p_unr with J the 90° turn.
    const Eigen::Vector2d drb{-rb.y(), rb.x()};
    const double grad_dtheta = -u.dot(drb) + yaw_weight * (yaw_err > 0   ? 1.0
                                                           : yaw_err < 0 ? -1.0
                                                                         : 0.0);
    const Eigen::Vector2d grad_pb{-(c * u.x() + s * u.y()), -(-s * u.x() + c * u.y())};
    output_gradient(out_ref, a, u, grad_dtheta, grad_ref);
    output_gradient(out_unr, b, grad_pb, -grad_dtheta, grad_unr);
  }
  return loss;
}

CameraPairEval evaluate_camera_pairs(const LocoNet& net, const std::vector<LocoNetSample>& samples,
                                     const std::vector<CameraLossPair>& pairs) {
  CameraPairEval e;
  e.count = static_cast<int>(pairs.size());
  if (pairs.empty()) return e;
  MatX in(kLocoNetInputs, samples.size());
  for (size_t i = 0; i < samples.size(); ++i) in.col(i) = samples[i].input;
  const MatX out = net.forward(in);
  std::vector<BevPoint> points;
  for (int i = 0; i < out.cols(); ++i) points.push_back(net.decode(out.col(i), in.col(i)));
  std::vector<double> pos, yaw;
  double loss = 0;
  for (const CameraLossPair& p : pairs) {
    const RelativePose truth = pose_from_pair(samples[p.ref].target, samples[p.unr].target);
    const RelativePose est = pose_from_pair(points[p.ref], points[p.unr]);
    pos.push_back(std::hypot(est.x - truth.x, est.y - truth.y));
    yaw.push_back(angle_diff_deg(est.yaw_deg, truth.yaw_deg));
    loss += camera_loss({est}, truth);
  }
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  e.pos_mean_m = std::accumulate(pos.begin(), pos.end(), 0.0) / pos.size();
  e.yaw_mean_deg = std::accumulate(yaw.begin(), yaw.end(), 0.0) / yaw.size();
  e.pos_median_m = median(pos);
  e.yaw_median_deg = median(yaw);
  e.loss_mean = loss / pairs.size();
  return e;
}

LocoNet finetune_loconet_camera_loss(const LocoNet& init, const std::vector<LocoNetSample>& given,
                                     const std::vector<CameraLossPair>& given_pairs,
                                     const CameraLossOptions& o,
                                     const std::function<void(int, double)>& progress) {
  CSRD_CHECK(given_pairs.size() >= 2, "camera-loss fine-tuning needs at least 2 pairs");
  std::vector<LocoNetSample> samples = given;
  std::vector<CameraLossPair> pairs = given_pairs;
  if (o.mirror) {
    const int n = static_cast<int>(given.size());
    for (const LocoNetSample& s : given) samples.push_back(mirrored(s));
    for (const CameraLossPair& p : given_pairs) pairs.push_back({p.ref + n, p.unr + n});
  }
  const LocoNetFrame frame = init.frame();
  std::vector<RelativePose> truths;
  for (const CameraLossPair& p : pairs)
    truths.push_back(pose_from_pair(samples[p.ref].target, samples[p.unr].target));
  std::vector<BevPoint> targets;  // in the network's output frame, for the supervised term
  for (const LocoNetSample& s : samples) targets.push_back(target_in_output_frame(s, frame));

  LocoNet net = init;
  Rng shuffle_rng = Rng::stream({o.seed, 0x43414d53ull});
  Rng dropout_rng = Rng::stream({o.seed, 0x43414d44ull});
  Adam adam(net.net().params(false), o.lr, o.weight_decay);
  std::vector<int> order(pairs.size());
  std::iota(order.begin(), order.end(), 0);
  const int n = static_cast<int>(pairs.size());
  const int steps_per_epoch = (n + o.batch_pairs - 1) / o.batch_pairs;
  const int total_steps = steps_per_epoch * o.epochs;
  int step = 0;
  for (int epoch = 0; epoch < o.epochs; ++epoch) {
    for (int i = n - 1; i > 0; --i) std::swap(order[i], order[shuffle_rng.uniform_int(0, i)]);
    double loss_sum = 0;
    for (int start = 0; start < n; start += o.batch_pairs) {
      const int end = std::min(n, start + o.batch_pairs);
      const int m = end - start;  // pairs; 2m columns, so even one pair has batch statistics
      MatX in(kLocoNetInputs, 2 * m);
      std::vector<BevPoint> t;
      for (int k = 0; k < m; ++k) {
        const CameraLossPair& p = pairs[order[start + k]];
        in.col(2 * k) = samples[p.ref].input;
        in.col(2 * k + 1) = samples[p.unr].input;
        t.push_back(targets[p.ref]);
        t.push_back(targets[p.unr]);
      }
      const double frac = static_cast<double>(step) / std::max(1, total_steps);
      adam.set_lr(cosine_decay_lr(o.lr, o.lr_final, frac));
      net.net().zero_grad();
      const MatX out = net.net().forward(in, true, dropout_rng);
      MatX grad = MatX::Zero(out.rows(), out.cols());
      VecX ga, gb;
      for (int k = 0; k < m; ++k) {
        const double l =
            camera_pair_loss(out.col(2 * k), in.col(2 * k), out.col(2 * k + 1), in.col(2 * k + 1),
                             frame, truths[order[start + k]], o.yaw_weight, &ga, &gb);
        loss_sum += l;
        grad.col(2 * k) += ga / m;
        grad.col(2 * k + 1) += gb / m;
      }
      if (o.supervised_weight > 0) {
        MatX sup_grad;
        loconet_loss(out, loconet_target(t), &sup_grad);
        grad += o.supervised_weight * sup_grad;
      }
      net.net().backward(grad);
      adam.step();
      ++step;
    }
    if (progress) progress(epoch, loss_sum / n);
  }
  return net;
}

}  // namespace csrd
