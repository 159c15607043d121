#include "pipeline/appearance_metric.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include "core/error.h"
#include "core/geometry.h"
#include "pipeline/appearance.h"

namespace csrd {

namespace {

bool part_present(const VecX& f, int p) {
  return f.segment(p * kAppearanceBinsPerPart, kAppearanceBinsPerPart).squaredNorm() > 0;
}

VecX imputed(const VecX& f, const VecX& part_mean) {
  VecX out = f;
  for (int p = 0; p < kAppearanceParts; ++p)
    if (!part_present(f, p))
      out.segment(p * kAppearanceBinsPerPart, kAppearanceBinsPerPart) =
          part_mean.segment(p * kAppearanceBinsPerPart, kAppearanceBinsPerPart);
  return out;
}

double sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }

// Within- and between-identity second moments of the cross-view feature differences.
struct PairMoments {
  MatX within, between;
  int positives = 0, negatives = 0;
};

PairMoments pair_moments(const std::vector<LabelledFrame>& frames, size_t begin, size_t end,
                         const VecX& part_mean) {
  PairMoments m;
  m.within = MatX::Zero(kAppearanceDims, kAppearanceDims);
  m.between = MatX::Zero(kAppearanceDims, kAppearanceDims);
  for (size_t f = begin; f < end; ++f) {
    const LabelledFrame& frame = frames[f];
    std::vector<std::vector<VecX>> filled(frame.size());
    for (size_t v = 0; v < frame.size(); ++v)
      for (const VecX& x : frame[v].features) filled[v].push_back(imputed(x, part_mean));
    for (size_t a = 0; a < frame.size(); ++a)
      for (size_t b = a + 1; b < frame.size(); ++b)
        for (size_t i = 0; i < filled[a].size(); ++i)
          for (size_t j = 0; j < filled[b].size(); ++j) {
            const VecX d = filled[a][i] - filled[b][j];
            const bool same = frame[a].ids[i] != 0 && frame[a].ids[i] == frame[b].ids[j];
            (same ? m.within : m.between).selfadjointView<Eigen::Lower>().rankUpdate(d);
            ++(same ? m.positives : m.negatives);
          }
  }
  m.within = m.within.selfadjointView<Eigen::Lower>();
  m.between = m.between.selfadjointView<Eigen::Lower>();
  if (m.positives > 0) m.within /= m.positives;
  if (m.negatives > 0) m.between /= m.negatives;
  return m;
}

// The XQDA subspace and diagonal metric for one (dims, ridge).
void solve_xqda(const PairMoments& m, int dims, double ridge, AppearanceMetric& metric) {
  const int n = kAppearanceDims;
  MatX within = m.within;
  within.diagonal().array() += ridge * within.trace() / n + 1e-12;
  const Eigen::GeneralizedSelfAdjointEigenSolver<MatX> solver(m.between, within);
  if (solver.info() != Eigen::Success)
    throw InputError("appearance metric", "train pairs", "the XQDA eigenproblem did not converge");
  const int k = std::min(dims, n);
  metric.projection = solver.eigenvectors().rightCols(k).rowwise().reverse();  // largest first
  metric.weights.resize(k);
  for (int c = 0; c < k; ++c) {
    const VecX w = metric.projection.col(c);
    const double s_within = w.dot(within * w), s_between = w.dot(m.between * w);
    // Directions where identities vary less than the nuisance (ratio < 1) get no weight.
    metric.weights(c) = std::max(0.0, 1.0 / s_within - 1.0 / std::max(s_between, 1e-300));
  }
}

// Balanced logistic regression of same/different on the distance (Newton's method on
// bias and scale), so similarity 0.5 is where both classes are equally likely.
void fit_calibration(const std::vector<LabelledFrame>& frames, AppearanceMetric& metric) {
  std::vector<double> pos, neg;
  for (const LabelledFrame& frame : frames) {
    std::vector<std::vector<VecX>> emb(frame.size());
    for (size_t v = 0; v < frame.size(); ++v)
      for (const VecX& f : frame[v].features) emb[v].push_back(metric.embed(f));
    for (size_t a = 0; a < frame.size(); ++a)
      for (size_t b = a + 1; b < frame.size(); ++b)
        for (size_t i = 0; i < emb[a].size(); ++i)
          for (size_t j = 0; j < emb[b].size(); ++j) {
            const bool same = frame[a].ids[i] != 0 && frame[a].ids[i] == frame[b].ids[j];
            (same ? pos : neg).push_back(metric.distance(emb[a][i], emb[b][j]));
          }
  }
  if (pos.empty() || neg.empty())
    throw InputError("appearance metric", "train pairs",
                     "needs both same-person and different-person cross-view pairs");
  // Distances are rescaled by their median for a well-conditioned Newton step.
  std::vector<double> all = pos;
  all.insert(all.end(), neg.begin(), neg.end());
  std::nth_element(all.begin(), all.begin() + all.size() / 2, all.end());
  const double unit = std::max(all[all.size() / 2], 1e-12);
  const double wp = 0.5 / pos.size(), wn = 0.5 / neg.size();
  Eigen::Vector2d theta(0, 1);  // (bias, scale) in units of `unit`
  for (int it = 0; it < 50; ++it) {
    Eigen::Vector2d grad = Eigen::Vector2d::Zero();
    Eigen::Matrix2d hess = Eigen::Matrix2d::Identity() * 1e-9;
    auto add = [&](double d, double label, double weight) {
      const Eigen::Vector2d x(1.0, -d / unit);
      const double p = sigmoid(theta.dot(x));
      grad += weight * (p - label) * x;
      hess += weight * p * (1 - p) * x * x.transpose();
    };
    for (double d : pos) add(d, 1.0, wp);
    for (double d : neg) add(d, 0.0, wn);
    const Eigen::Vector2d step = hess.ldlt().solve(grad);
    theta -= step;
    if (step.norm() < 1e-12) break;
  }
  metric.bias = theta(0);
  metric.scale = theta(1) / unit;
}

// Retrieval by the metric's distance (its calibration is monotone, so rank-1 and AUC need
// only the distance), embedding each detection once.
RetrievalScore distance_retrieval_score(const std::vector<LabelledFrame>& frames,
                                        const AppearanceMetric& metric) {
  std::vector<LabelledFrame> embedded = frames;
  for (LabelledFrame& frame : embedded)
    for (LabelledView& view : frame)
      for (VecX& f : view.features) f = metric.embed(f);
  return retrieval_score(embedded,
                         [&](const VecX& a, const VecX& b) { return -metric.distance(a, b); });
}

}  // namespace

VecX AppearanceMetric::embed(const VecX& feature) const {
  CSRD_CHECK(feature.size() == projection.rows(), "appearance feature size");
  return projection.transpose() * imputed(feature, part_mean);
}

double AppearanceMetric::distance(const VecX& a, const VecX& b) const {
  return (weights.array() * (a - b).array().square()).sum();
}

double AppearanceMetric::similarity(const VecX& a, const VecX& b) const {
  return sigmoid(bias - scale * distance(a, b));
}

Json AppearanceMetric::to_json() const {
  Json j;
  j["method"] = "xqda";
  j["feature_dims"] = static_cast<int>(projection.rows());
  j["subspace_dims"] = dims();
  j["bias"] = bias;
  j["scale"] = scale;
  auto vec = [](const VecX& v) {
    Json a = Json::array();
    for (int k = 0; k < v.size(); ++k) a.push_back(v(k));
    return a;
  };
  j["part_mean"] = vec(part_mean);
  j["weights"] = vec(weights);
  Json rows = Json::array();  // projection, one feature dimension per row
  for (int r = 0; r < projection.rows(); ++r) rows.push_back(vec(projection.row(r).transpose()));
  j["projection"] = rows;
  return j;
}

AppearanceMetric AppearanceMetric::from_json(const JsonView& v) {
  AppearanceMetric m;
  if (v.at("method").as_string() != "xqda") v.at("method").fail("expected \"xqda\"");
  const int n = v.at("feature_dims").as_int();
  if (n != kAppearanceDims)
    v.at("feature_dims")
        .fail("expected " + std::to_string(kAppearanceDims) +
              " (this build's appearance features); retrain with csrd tune");
  const int k = v.at("subspace_dims").as_int();
  if (k < 1 || k > n) v.at("subspace_dims").fail("expected 1 ... feature_dims");
  auto vec = [](const JsonView& a, int size) {
    a.expect_array(static_cast<size_t>(size));
    VecX out(size);
    for (int i = 0; i < size; ++i) out(i) = a.at(static_cast<size_t>(i)).as_number();
    return out;
  };
  m.bias = v.at("bias").as_number();
  m.scale = v.at("scale").as_number();
  if (m.scale < 0) v.at("scale").fail("expected >= 0");
  m.part_mean = vec(v.at("part_mean"), n);
  m.weights = vec(v.at("weights"), k);
  if ((m.weights.array() < 0).any()) v.at("weights").fail("weights must be >= 0");
  const JsonView rows = v.at("projection");
  rows.expect_array(static_cast<size_t>(n));
  m.projection.resize(n, k);
  for (int r = 0; r < n; ++r) m.projection.row(r) = vec(rows.at(static_cast<size_t>(r)), k);
  return m;
}

RetrievalScore retrieval_score(const std::vector<LabelledFrame>& frames,
                               const std::function<double(const VecX&, const VecX&)>& similarity) {
  RetrievalScore out;
  int hits = 0;
  std::vector<std::pair<double, bool>> scored;  // (similarity, same) of cross-view pairs
  for (const LabelledFrame& frame : frames)
    for (size_t a = 0; a < frame.size(); ++a)
      for (size_t b = 0; b < frame.size(); ++b) {
        if (a == b) continue;
        const LabelledView& va = frame[a];
        const LabelledView& vb = frame[b];
        for (size_t i = 0; i < va.features.size(); ++i) {
          double best = -std::numeric_limits<double>::infinity();
          bool best_same = false, has_match = false;
          for (size_t j = 0; j < vb.features.size(); ++j) {
            const double s = similarity(va.features[i], vb.features[j]);
            const bool same = va.ids[i] != 0 && va.ids[i] == vb.ids[j];
            has_match |= same;
            if (s > best) best = s, best_same = same;
            if (a < b) scored.push_back({s, same});
          }
          if (has_match) ++out.queries, hits += best_same;
        }
      }
  out.rank1 = out.queries ? static_cast<double>(hits) / out.queries : 0;
  // AUC = P(similarity of a same pair > that of a different pair), ties counting half.
  std::sort(scored.begin(), scored.end(),
            [](const auto& x, const auto& y) { return x.first < y.first; });
  double rank_sum = 0, positives = 0;
  for (size_t i = 0; i < scored.size();) {
    size_t j = i;
    while (j < scored.size() && scored[j].first == scored[i].first) ++j;
    const double mid_rank = 0.5 * (i + j - 1);  // 0-based average rank of the tie group
    for (size_t t = i; t < j; ++t)
      if (scored[t].second) rank_sum += mid_rank, ++positives;
    i = j;
  }
  const double negatives = static_cast<double>(scored.size()) - positives;
  if (positives > 0 && negatives > 0)
    out.auc = (rank_sum - positives * (positives - 1) / 2) / (positives * negatives);
  return out;
}

AppearanceMetric fit_appearance_metric(const std::vector<LabelledFrame>& frames,
                                       const AppearanceMetricOptions& options,
                                       AppearanceMetricReport* report) {
  if (options.subspace_dims.empty() || options.ridges.empty())
    throw InputError("appearance metric", "options", "needs at least one dims and ridge value");
  for (const LabelledFrame& frame : frames)
    for (const LabelledView& v : frame) {
      CSRD_CHECK(v.features.size() == v.ids.size(), "one id per detection");
      for (const VecX& f : v.features) CSRD_CHECK(f.size() == kAppearanceDims, "feature size");
    }
  AppearanceMetric metric;
  // Part means over every detection that has the part.
  metric.part_mean = VecX::Zero(kAppearanceDims);
  for (int p = 0; p < kAppearanceParts; ++p) {
    VecX sum = VecX::Zero(kAppearanceBinsPerPart);
    int count = 0;
    for (const LabelledFrame& frame : frames)
      for (const LabelledView& v : frame)
        for (const VecX& f : v.features)
          if (part_present(f, p))
            sum += f.segment(p * kAppearanceBinsPerPart, kAppearanceBinsPerPart), ++count;
    if (count > 0)
      metric.part_mean.segment(p * kAppearanceBinsPerPart, kAppearanceBinsPerPart) = sum / count;
  }
  const size_t n_val = static_cast<size_t>(std::floor(options.validation_share * frames.size()));
  const size_t n_fit = frames.size() - n_val;
  AppearanceMetricReport rep;
  rep.chosen_dims = options.subspace_dims.front();
  rep.chosen_ridge = options.ridges.front();
  const std::vector<LabelledFrame> validation(frames.begin() + n_fit, frames.end());
  if (n_val > 0 && (options.subspace_dims.size() > 1 || options.ridges.size() > 1)) {
    const PairMoments fit = pair_moments(frames, 0, n_fit, metric.part_mean);
    double best = -1;
    for (int dims : options.subspace_dims)
      for (double ridge : options.ridges) {
        AppearanceMetric candidate = metric;
        solve_xqda(fit, dims, ridge, candidate);
        const RetrievalScore s = distance_retrieval_score(validation, candidate);
        if (s.rank1 > best + 1e-12)
          best = s.rank1, rep.chosen_dims = dims, rep.chosen_ridge = ridge;
      }
  }
  const PairMoments all = pair_moments(frames, 0, frames.size(), metric.part_mean);
  if (all.positives == 0 || all.negatives == 0)
    throw InputError("appearance metric", "train pairs",
                     "needs both same-person and different-person cross-view pairs");
  solve_xqda(all, rep.chosen_dims, rep.chosen_ridge, metric);
  fit_calibration(frames, metric);
  if (report) {
    rep.train_frames = static_cast<int>(frames.size());
    rep.positive_pairs = all.positives;
    rep.negative_pairs = all.negatives;
    if (n_val > 0) {
      // The refitted metric has seen the validation frames: this is the selection's
      // score, taken from a metric fitted without them.
      AppearanceMetric held = metric;
      solve_xqda(pair_moments(frames, 0, n_fit, metric.part_mean), rep.chosen_dims,
                 rep.chosen_ridge, held);
      const RetrievalScore s = distance_retrieval_score(validation, held);
      const RetrievalScore h = retrieval_score(validation, appearance_similarity);
      rep.validation_rank1 = s.rank1;
      rep.validation_auc = s.auc;
      rep.validation_rank1_histogram = h.rank1;
      rep.validation_auc_histogram = h.auc;
    }
    *report = rep;
  }
  return metric;
}

}  // namespace csrd
