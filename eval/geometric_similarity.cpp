#include "eval/geometric_similarity.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace csrd {

namespace {
// Pairwise distances divided by their maximum; empty when the maximum is 0.
std::vector<double> normalized_distances(const std::vector<Vec2>& p) {
  std::vector<double> d(p.size() * p.size());
  double max = 0.0;
  for (size_t i = 0; i < p.size(); ++i)
    for (size_t j = 0; j < p.size(); ++j) {
      d[i * p.size() + j] = (p[i] - p[j]).norm();
      max = std::max(max, d[i * p.size() + j]);
    }
  if (max <= 0.0) return {};
  for (double& v : d) v /= max;
  return d;
}
}  // namespace

std::optional<double> geometric_similarity(const std::vector<Vec2>& predicted,
                                           const std::vector<Vec2>& truth) {
  CSRD_CHECK(predicted.size() == truth.size(), "point sets must correspond");
  if (predicted.size() < 2) return std::nullopt;
  const std::vector<double> dp = normalized_distances(predicted), dg = normalized_distances(truth);
  if (dp.empty() || dg.empty()) return std::nullopt;
  double dot = 0, np = 0, ng = 0;
  for (size_t i = 0; i < dp.size(); ++i) {
    dot += dp[i] * dg[i];
    np += dp[i] * dp[i];
    ng += dg[i] * dg[i];
  }
  return dot / std::sqrt(np * ng);
}

std::optional<double> frame_geometric_similarity(const IdProtocolFrame& frame) {
  std::vector<Vec2> p, g;
  for (const auto& e : frame.errors) {
    p.push_back(e.predicted.position);
    g.push_back(e.truth.position);
  }
  return geometric_similarity(p, g);
}

GeoSimSummary summarize_geometric_similarity(const std::vector<std::optional<double>>& frames) {
  GeoSimSummary s;
  double sum = 0;
  for (const auto& v : frames)
    if (v) {
      ++s.frames_scored;
      sum += *v;
    }
  if (s.frames_scored) s.mean_percent = 100.0 * sum / s.frames_scored;
  return s;
}

}  // namespace csrd
