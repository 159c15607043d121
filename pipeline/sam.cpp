#include "pipeline/sam.h"

#include <algorithm>
#include <cmath>

#include "core/geometry.h"

namespace csrd {

std::vector<CandidatePair> top_k_pairs(const MatX& s, int k) {
  std::vector<CandidatePair> all;
  for (int i = 0; i < s.rows(); ++i)
    for (int j = 0; j < s.cols(); ++j) all.push_back({i, j, s(i, j)});
  std::stable_sort(all.begin(), all.end(), [](const CandidatePair& a, const CandidatePair& b) {
    return a.similarity > b.similarity;
  });
  std::vector<char> used_ref(s.rows(), 0), used_unr(s.cols(), 0);
  std::vector<CandidatePair> out;
  for (const auto& p : all) {
    if (static_cast<int>(out.size()) >= k) break;
    if (used_ref[p.ref] || used_unr[p.unr]) continue;
    used_ref[p.ref] = used_unr[p.unr] = 1;
    out.push_back(p);
  }
  return out;
}

RelativePose pose_from_pair(const BevPoint& ref, const BevPoint& unr) {
  RelativePose t;
  t.yaw_deg = wrap_deg(ref.yaw_deg - unr.yaw_deg);
  const double c = std::cos(deg_to_rad(t.yaw_deg)), s = std::sin(deg_to_rad(t.yaw_deg));
  t.x = ref.x - (c * unr.x - s * unr.y);
  t.y = ref.y - (s * unr.x + c * unr.y);
  return t;
}

BevPoint transform_point(const RelativePose& t, const BevPoint& p) {
  const double c = std::cos(deg_to_rad(t.yaw_deg)), s = std::sin(deg_to_rad(t.yaw_deg));
  return {t.x + c * p.x - s * p.y, t.y + s * p.x + c * p.y, wrap_deg(p.yaw_deg + t.yaw_deg)};
}

RelativePose compose(const RelativePose& a, const RelativePose& b) {
  const BevPoint p = transform_point(a, {b.x, b.y, b.yaw_deg});
  return {p.x, p.y, p.yaw_deg};
}

RelativePose inverse(const RelativePose& a) {
  const double c = std::cos(deg_to_rad(a.yaw_deg)), s = std::sin(deg_to_rad(a.yaw_deg));
  return {-(c * a.x + s * a.y), -(-s * a.x + c * a.y), wrap_deg(-a.yaw_deg)};
}

int select_candidate(const std::vector<RelativePose>& c, CameraSelection selection, Rng& rng) {
  if (c.empty()) return -1;
  if (selection == CameraSelection::kMax) return 0;
  if (selection == CameraSelection::kRandom)
    return rng.uniform_int(0, static_cast<int>(c.size()) - 1);
  double mx = 0, my = 0;
  for (const auto& p : c) mx += p.x, my += p.y;
  mx /= c.size(), my /= c.size();
  int best = 0;
  double best_d = 1e300;
  for (size_t k = 0; k < c.size(); ++k) {
    const double d = std::hypot(c[k].x - mx, c[k].y - my);
    if (d < best_d) best_d = d, best = static_cast<int>(k);
  }
  return best;
}

double camera_loss(const std::vector<RelativePose>& c, const RelativePose& truth) {
  double loss = 0;
  for (const auto& p : c)
    loss += std::hypot(p.x - truth.x, p.y - truth.y) +
            deg_to_rad(angle_diff_deg(p.yaw_deg, truth.yaw_deg));
  return loss;
}

}  // namespace csrd
