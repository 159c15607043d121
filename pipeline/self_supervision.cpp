#include "pipeline/self_supervision.h"

#include <cmath>

#include "core/geometry.h"

namespace csrd {

MatX pseudo_similarity(const SelfSupervisionFrame& f, int a, int b, double alpha) {
  const ViewFeatures& va = f.views[a];
  const ViewFeatures& vb = f.views[b];
  auto pose_of = [&](int view) -> RelativePose {
    auto it = f.registration.cameras.find(view);
    return it == f.registration.cameras.end() ? RelativePose{} : it->second;
  };
  const RelativePose pa = pose_of(va.view), pb = pose_of(vb.view);
  const int na = static_cast<int>(va.points.size()), nb = static_cast<int>(vb.points.size());
  MatX dist(na, nb), ang(na, nb);
  for (int i = 0; i < na; ++i)
    for (int j = 0; j < nb; ++j) {
      const BevPoint p = transform_point(pa, va.points[i]), q = transform_point(pb, vb.points[j]);
      dist(i, j) = 1.0 / (std::hypot(p.x - q.x, p.y - q.y) + 0.1);
      ang(i, j) = 1.0 / (deg_to_rad(angle_diff_deg(p.yaw_deg, q.yaw_deg)) + 0.1);
    }
  for (int i = 0; i < na; ++i) {
    dist.row(i) /= dist.row(i).sum();
    ang.row(i) /= ang.row(i).sum();
  }
  return alpha * dist + (1 - alpha) * ang;
}

VecX train_selfsup_weights(const std::vector<SelfSupervisionFrame>& frames,
                           const SelfSupervisionOptions& o, double* loss_out) {
  struct Pair {
    const VecX* a;
    const VecX* b;
    double target;
  };
  std::vector<Pair> pairs;
  std::vector<MatX> keep;
  for (const auto& f : frames) {
    // Views registered to the reference only (pose known or the reference itself).
    for (size_t a = 0; a < f.views.size(); ++a)
      for (size_t b = a + 1; b < f.views.size(); ++b) {
        if (f.views[a].appearance.empty() || f.views[b].appearance.empty()) continue;
        const bool ra = a == 0 || f.registration.cameras.count(f.views[a].view);
        const bool rb = f.registration.cameras.count(f.views[b].view);
        if (!ra || !rb) continue;
        keep.push_back(pseudo_similarity(f, static_cast<int>(a), static_cast<int>(b), o.alpha));
        const MatX& p = keep.back();
        for (int i = 0; i < p.rows(); ++i)
          for (int j = 0; j < p.cols(); ++j)
            pairs.push_back({&f.views[a].appearance[i], &f.views[b].appearance[j], p(i, j)});
      }
  }
  VecX theta = VecX::Zero(kAppearanceDims);  // w = exp(theta) keeps the weights positive
  VecX m = VecX::Zero(kAppearanceDims), v = VecX::Zero(kAppearanceDims);
  double loss = 0;
  for (int epoch = 0; epoch < o.epochs && !pairs.empty(); ++epoch) {
    const VecX w = theta.array().exp().matrix();
    VecX grad = VecX::Zero(kAppearanceDims);
    loss = 0;
    for (const Pair& pr : pairs) {
      // s = mean over parts of A / sqrt(Na Nb), A = Σ w a b, N = Σ w a².
      double s = 0;
      int parts = 0;
      VecX ds = VecX::Zero(kAppearanceDims);
      for (int p = 0; p < kAppearanceParts; ++p) {
        const int o0 = p * kAppearanceBinsPerPart, n = kAppearanceBinsPerPart;
        const auto a = pr.a->segment(o0, n).array(), b = pr.b->segment(o0, n).array();
        const auto wp = w.segment(o0, n).array();
        const double na = (wp * a * a).sum(), nb = (wp * b * b).sum();
        if (na <= 0 || nb <= 0) continue;
        const double r = 1.0 / std::sqrt(na * nb), sp = (wp * a * b).sum() * r;
        s += sp;
        ++parts;
        ds.segment(o0, n) = (a * b * r - 0.5 * sp * (a * a / na + b * b / nb)).matrix();
      }
      if (!parts) continue;
      s /= parts;
      const double e = s - pr.target;
      loss += e * e;
      grad += (2 * e / parts) * ds;
    }
    loss /= pairs.size();
    grad = (grad.array() * w.array()).matrix() / pairs.size();
    m = 0.9 * m + 0.1 * grad;
    v = 0.999 * v + 0.001 * grad.cwiseAbs2();
    const double c1 = 1 - std::pow(0.9, epoch + 1), c2 = 1 - std::pow(0.999, epoch + 1);
    theta.array() -= o.lr * (m.array() / c1) / ((v.array() / c2).sqrt() + 1e-8);
  }
  if (loss_out) *loss_out = loss;
  VecX w = theta.array().exp().matrix();
  return w / w.mean();
}

}  // namespace csrd
