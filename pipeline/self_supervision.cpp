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

namespace {

struct Pair {
  const VecX* a;
  const VecX* b;
  double target;
};

// One row of a pseudo-similarity matrix: a detection of one view against every detection
// of another.
struct Row {
  const VecX* a;
  std::vector<const VecX*> b;
  std::vector<double> target;
};

// The rows of every frame's registered view pairs with their pseudo-similarity targets;
// `features` picks a view's per-detection vectors.
std::vector<Row> selfsup_rows(const std::vector<SelfSupervisionFrame>& frames, double alpha,
                              const std::vector<VecX>& (*features)(const ViewFeatures&)) {
  std::vector<Row> rows;
  for (const auto& f : frames) {
    // Views registered to the reference only (pose known or the reference itself).
    for (size_t a = 0; a < f.views.size(); ++a)
      for (size_t b = a + 1; b < f.views.size(); ++b) {
        if (features(f.views[a]).empty() || features(f.views[b]).empty()) continue;
        const bool ra = a == 0 || f.registration.cameras.count(f.views[a].view);
        const bool rb = f.registration.cameras.count(f.views[b].view);
        if (!ra || !rb) continue;
        const MatX p = pseudo_similarity(f, static_cast<int>(a), static_cast<int>(b), alpha);
        for (int i = 0; i < p.rows(); ++i) {
          Row row{&features(f.views[a])[i], {}, {}};
          for (int j = 0; j < p.cols(); ++j) {
            row.b.push_back(&features(f.views[b])[j]);
            row.target.push_back(p(i, j));
          }
          rows.push_back(std::move(row));
        }
      }
  }
  return rows;
}

std::vector<Pair> flatten(const std::vector<Row>& rows) {
  std::vector<Pair> pairs;
  for (const Row& r : rows)
    for (size_t j = 0; j < r.b.size(); ++j) pairs.push_back({r.a, r.b[j], r.target[j]});
  return pairs;
}

// Adam's update of theta = log w (keeps the weights positive) from the gradient in w.
struct LogWeightAdam {
  VecX theta, m, v;
  int step = 0;
  explicit LogWeightAdam(int dims)
      : theta(VecX::Zero(dims)), m(VecX::Zero(dims)), v(VecX::Zero(dims)) {}
  VecX weights() const { return theta.array().exp().matrix(); }
  void update(const VecX& grad_w, double lr) {
    const VecX grad = (grad_w.array() * weights().array()).matrix();
    ++step;
    m = 0.9 * m + 0.1 * grad;
    v = 0.999 * v + 0.001 * grad.cwiseAbs2();
    const double c1 = 1 - std::pow(0.9, step), c2 = 1 - std::pow(0.999, step);
    theta.array() -= lr * (m.array() / c1) / ((v.array() / c2).sqrt() + 1e-8);
  }
  VecX normalised_weights() const {
    const VecX w = weights();
    return w / w.mean();
  }
};

// Full-batch Adam on log w. `similarity` gives a pair's similarity, its gradient with
// respect to w times `divisor` in `ds`, and `divisor` (kept apart so the histogram weights
// stay bit-identical to their first implementation); false skips the pair.
template <typename Similarity>
VecX fit_log_weights(const std::vector<Pair>& pairs, int dims, const SelfSupervisionOptions& o,
                     Similarity similarity, double* loss_out) {
  LogWeightAdam adam(dims);
  double loss = 0;
  for (int epoch = 0; epoch < o.epochs && !pairs.empty(); ++epoch) {
    const VecX w = adam.weights();
    VecX grad = VecX::Zero(dims), ds(dims);
    loss = 0;
    for (const Pair& pr : pairs) {
      double s = 0, divisor = 1;
      if (!similarity(*pr.a, *pr.b, w, &s, &ds, &divisor)) continue;
      const double e = s - pr.target;
      loss += e * e;
      grad += (2 * e / divisor) * ds;
    }
    loss /= pairs.size();
    adam.update(grad / pairs.size(), o.lr);
  }
  if (loss_out) *loss_out = loss;
  return adam.normalised_weights();
}

const std::vector<VecX>& histograms(const ViewFeatures& v) { return v.appearance; }
const std::vector<VecX>& embeddings(const ViewFeatures& v) { return v.reid; }

}  // namespace

VecX train_selfsup_weights(const std::vector<SelfSupervisionFrame>& frames,
                           const SelfSupervisionOptions& o, double* loss_out) {
  // s = mean over parts of A / sqrt(Na Nb), A = sum w a b, N = sum w a^2.
  auto similarity = [](const VecX& av, const VecX& bv, const VecX& w, double* s_out, VecX* ds,
                       double* divisor) {
    double s = 0;
    int parts = 0;
    ds->setZero();
    for (int p = 0; p < kAppearanceParts; ++p) {
      const int o0 = p * kAppearanceBinsPerPart, n = kAppearanceBinsPerPart;
      const auto a = av.segment(o0, n).array(), b = bv.segment(o0, n).array();
      const auto wp = w.segment(o0, n).array();
      const double na = (wp * a * a).sum(), nb = (wp * b * b).sum();
      if (na <= 0 || nb <= 0) continue;
      const double r = 1.0 / std::sqrt(na * nb), sp = (wp * a * b).sum() * r;
      s += sp;
      ++parts;
      ds->segment(o0, n) = (a * b * r - 0.5 * sp * (a * a / na + b * b / nb)).matrix();
    }
    if (!parts) return false;
    *s_out = s / parts;
    *divisor = parts;
    return true;
  };
  return fit_log_weights(flatten(selfsup_rows(frames, o.alpha, histograms)), kAppearanceDims, o,
                         similarity, loss_out);
}

VecX train_cnn_selfsup_weights(const std::vector<SelfSupervisionFrame>& frames, int dims,
                               const ReidCalibration& calibration, const SelfSupervisionOptions& o,
                               double* loss_out) {
  // Each row of the predicted matrix is normalised like the pseudo-similarity's rows
  // (q_j = s_j / sum_k s_k), so the loss compares two distributions over the other view's
  // detections instead of pulling every calibrated probability down to a row share.
  // s = sigmoid(bias + scale c), c = A / sqrt(Na Nb) with A = sum w a b, N = sum w a^2.
  const std::vector<Row> rows = selfsup_rows(frames, o.alpha, embeddings);
  size_t entries = 0;
  for (const Row& r : rows) entries += r.b.size();
  LogWeightAdam adam(dims);
  double loss = 0;
  for (int epoch = 0; epoch < o.epochs && entries; ++epoch) {
    const VecX w = adam.weights();
    const auto wa = w.array();
    VecX grad = VecX::Zero(dims);
    loss = 0;
    std::vector<double> s;
    std::vector<VecX> ds;
    for (const Row& r : rows) {
      const auto a = r.a->array();
      const double na = (wa * a * a).sum();
      s.assign(r.b.size(), 0.0);
      ds.assign(r.b.size(), VecX::Zero(dims));
      double sum = 0;
      VecX dsum = VecX::Zero(dims);
      for (size_t j = 0; j < r.b.size(); ++j) {
        const auto b = r.b[j]->array();
        const double nb = (wa * b * b).sum();
        if (na <= 0 || nb <= 0) continue;
        const double inv = 1.0 / std::sqrt(na * nb), c = (wa * a * b).sum() * inv;
        s[j] = calibration.similarity(c);
        ds[j] = (s[j] * (1 - s[j]) * calibration.scale *
                 (a * b * inv - 0.5 * c * (a * a / na + b * b / nb)))
                    .matrix();
        sum += s[j];
        dsum += ds[j];
      }
      if (sum <= 0) continue;
      for (size_t j = 0; j < r.b.size(); ++j) {
        const double q = s[j] / sum, e = q - r.target[j];
        loss += e * e;
        grad += (2 * e / sum) * (ds[j] - q * dsum);
      }
    }
    loss /= entries;
    adam.update(grad / entries, o.lr);
  }
  if (loss_out) *loss_out = loss;
  return adam.normalised_weights();
}

}  // namespace csrd
