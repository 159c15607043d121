#include "pipeline/registration.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.h"
#include "core/geometry.h"

namespace csrd {

double FrameObservation::sim(int a, int i, int b, int j) const {
  if (a < b) return similarity.at({a, b})(i, j);
  return similarity.at({b, a})(j, i);
}

Eigen::Matrix2d ray_noise_covariance(const BevPoint& p, const RayNoiseModel& m) {
  Eigen::Matrix2d c = m.floor_m * m.floor_m * Eigen::Matrix2d::Identity();
  const double d = std::hypot(p.x, p.y);
  if (d > 1e-9) {
    const Eigen::Vector2d u(p.x / d, p.y / d), v(-u.y(), u.x());
    const double sa = m.along_per_m * d, sc = m.cross_per_m * d;
    c += sa * sa * u * u.transpose() + sc * sc * v * v.transpose();
  }
  return c;
}

namespace {

Eigen::Matrix2d rotation2(double th) {
  Eigen::Matrix2d r;
  r << std::cos(th), -std::sin(th), std::sin(th), std::cos(th);
  return r;
}

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) { return parent[x] == x ? x : parent[x] = find(parent[x]); }
  void unite(int a, int b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

struct Node {
  int view_index, detection;
  BevPoint p;                                         // in the reference frame
  Eigen::Matrix2d cov = Eigen::Matrix2d::Identity();  // of p, with RayNoiseModel enabled
};

bool gates_pass(const Node& a, const Node& b, double s, const MatchingOptions& opt,
                const RayNoiseModel& noise, double* dist) {
  *dist = std::hypot(a.p.x - b.p.x, a.p.y - b.p.y);
  if (noise.enabled && noise.match_scale_m > 0) {
    const Eigen::Vector2d r(a.p.x - b.p.x, a.p.y - b.p.y);
    *dist = noise.match_scale_m * std::sqrt(r.dot((a.cov + b.cov).ldlt().solve(r)));
  }
  return *dist <= opt.max_distance_m && s >= opt.min_similarity &&
         angle_diff_deg(a.p.yaw_deg, b.p.yaw_deg) <= opt.max_angle_deg;
}

double circular_mean_deg(const std::vector<double>& yaws) {
  double s = 0, c = 0;
  for (double y : yaws) s += std::sin(deg_to_rad(y)), c += std::cos(deg_to_rad(y));
  return wrap_deg(rad_to_deg(std::atan2(s, c)));
}

RegisteredSubject fuse(const std::vector<int>& member_nodes, const std::vector<Node>& nodes,
                       const FrameObservation& obs, bool mean_of_many, bool weighted) {
  std::vector<int> m = member_nodes;
  // Reference view first, then by view and index: the first is the representative.
  std::sort(m.begin(), m.end(), [&](int a, int b) {
    return std::make_pair(nodes[a].view_index, nodes[a].detection) <
           std::make_pair(nodes[b].view_index, nodes[b].detection);
  });
  RegisteredSubject s;
  for (int k : m) s.members.push_back({obs.views[nodes[k].view_index].view, nodes[k].detection});
  if (m.size() == 1) {
    s.point = nodes[m[0]].p;
  } else if (m.size() == 2 || mean_of_many) {
    double x = 0, y = 0;
    std::vector<double> yaws;
    for (int k : m) x += nodes[k].p.x, y += nodes[k].p.y, yaws.push_back(nodes[k].p.yaw_deg);
    s.point.x = x / m.size();
    s.point.y = y / m.size();
    s.point.yaw_deg = circular_mean_deg(yaws);
    if (weighted) {
      // Information-weighted mean: with two views, near the intersection of the two rays.
      Eigen::Matrix2d info = Eigen::Matrix2d::Zero();
      Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
      for (int k : m) {
        const Eigen::Matrix2d w = nodes[k].cov.inverse();
        info += w;
        rhs += w * Eigen::Vector2d(nodes[k].p.x, nodes[k].p.y);
      }
      const Eigen::Vector2d xy = info.ldlt().solve(rhs);
      if (xy.allFinite()) s.point.x = xy.x(), s.point.y = xy.y();
    }
  } else {
    // Paper Eq. 5: the member nearest the centroid stands for the cluster.
    double cx = 0, cy = 0;
    for (int k : m) cx += nodes[k].p.x, cy += nodes[k].p.y;
    cx /= m.size(), cy /= m.size();
    int best = m[0];
    double best_d = 1e300;
    for (int k : m) {
      const double d = std::hypot(nodes[k].p.x - cx, nodes[k].p.y - cy);
      if (d < best_d) best_d = d, best = k;
    }
    s.point = nodes[best].p;
  }
  return s;
}

std::optional<RelativePose> sam_pose(const std::vector<BevPoint>& ref,
                                     const std::vector<BevPoint>& unr, const MatX& sim,
                                     const PoseOptions& opt, Rng& rng) {
  const auto pairs = top_k_pairs(sim, opt.top_k);
  if (pairs.empty()) return std::nullopt;
  std::vector<RelativePose> cand;
  for (const auto& p : pairs) cand.push_back(pose_from_pair(ref[p.ref], unr[p.unr]));
  return cand[select_candidate(cand, opt.selection, rng)];
}

// Greedy one-to-one matching of transformed unr points to ref points inside the gates;
// returns (ref, unr, distance).
struct Match {
  int ref, unr;
  double dist;
};
// With covariances (and scale > 0) the distance is scale times the Mahalanobis distance.
struct MatchCovariances {
  const std::vector<Eigen::Matrix2d>* ref = nullptr;
  const std::vector<Eigen::Matrix2d>* unr_in_ref = nullptr;
  double scale_m = 0;
};
std::vector<Match> greedy_matches(const std::vector<BevPoint>& ref,
                                  const std::vector<BevPoint>& unr_in_ref, const MatX& sim,
                                  double radius, double max_angle, double min_sim,
                                  const MatchCovariances& cov = {}) {
  std::vector<Match> all;
  for (size_t i = 0; i < ref.size(); ++i)
    for (size_t j = 0; j < unr_in_ref.size(); ++j) {
      double d = std::hypot(ref[i].x - unr_in_ref[j].x, ref[i].y - unr_in_ref[j].y);
      if (cov.scale_m > 0) {
        const Eigen::Vector2d r(ref[i].x - unr_in_ref[j].x, ref[i].y - unr_in_ref[j].y);
        const Eigen::Matrix2d c = (*cov.ref)[i] + (*cov.unr_in_ref)[j];
        d = cov.scale_m * std::sqrt(r.dot(c.inverse() * r));
      }
      if (d > radius || sim(i, j) < min_sim) continue;
      if (angle_diff_deg(ref[i].yaw_deg, unr_in_ref[j].yaw_deg) > max_angle) continue;
      all.push_back({static_cast<int>(i), static_cast<int>(j), d});
    }
  std::stable_sort(all.begin(), all.end(),
                   [](const Match& a, const Match& b) { return a.dist < b.dist; });
  std::vector<char> ur(ref.size(), 0), uu(unr_in_ref.size(), 0);
  std::vector<Match> out;
  for (const auto& m : all) {
    if (ur[m.ref] || uu[m.unr]) continue;
    ur[m.ref] = uu[m.unr] = 1;
    out.push_back(m);
  }
  return out;
}

// Gauss-Newton on (θ, t): position residuals / σp and yaw residuals / σθ.
RelativePose refine_pose(RelativePose t, const std::vector<BevPoint>& ref,
                         const std::vector<BevPoint>& unr, const std::vector<Match>& m,
                         const RefinementOptions& opt, const RayNoiseModel& noise) {
  const double wp = 1.0 / opt.sigma_pos_m;
  const double wa = 1.0 / deg_to_rad(opt.sigma_yaw_deg);
  double th = deg_to_rad(t.yaw_deg);
  const bool ray = noise.enabled;
  for (int it = 0; it < 10; ++it) {
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    const double c = std::cos(th), s = std::sin(th);
    const Eigen::Matrix2d rot = rotation2(th);
    for (const auto& mm : m) {
      const BevPoint& a = ref[mm.ref];
      const BevPoint& b = unr[mm.unr];
      // r = a - (R b + t)
      const double rx = a.x - (c * b.x - s * b.y + t.x), ry = a.y - (s * b.x + c * b.y + t.y);
      Eigen::Vector3d jx(-(-s * b.x - c * b.y), -1, 0), jy(-(c * b.x - s * b.y), 0, -1);
      if (ray) {
        // Weighted by the inverse of the residual's covariance (both points' ray noise).
        const Eigen::Matrix2d w = (ray_noise_covariance(a, noise) +
                                   rot * ray_noise_covariance(b, noise) * rot.transpose())
                                      .inverse();
        Eigen::Matrix<double, 2, 3> jac;
        jac.row(0) = jx.transpose(), jac.row(1) = jy.transpose();
        H += jac.transpose() * w * jac;
        g += jac.transpose() * w * Eigen::Vector2d(rx, ry);
      } else {
        H += wp * wp * (jx * jx.transpose() + jy * jy.transpose());
        g += wp * wp * (jx * rx + jy * ry);
      }
      const double ra = deg_to_rad(wrap_deg(a.yaw_deg - b.yaw_deg - rad_to_deg(th)));
      Eigen::Vector3d ja(-1, 0, 0);
      H += wa * wa * ja * ja.transpose();
      g += wa * wa * ja * ra;
    }
    const Eigen::Vector3d step = -H.ldlt().solve(g);
    if (!step.allFinite()) break;
    th += step(0), t.x += step(1), t.y += step(2);
    if (step.norm() < 1e-9) break;
  }
  t.yaw_deg = wrap_deg(rad_to_deg(th));
  return t;
}

// The rigid transform mapping b1 -> a1 and b2 -> a2 best (rotation from the two
// directions, translation from the midpoints).
RelativePose two_point_pose(const BevPoint& a1, const BevPoint& a2, const BevPoint& b1,
                            const BevPoint& b2) {
  const double th = std::atan2(a2.y - a1.y, a2.x - a1.x) - std::atan2(b2.y - b1.y, b2.x - b1.x);
  const double c = std::cos(th), s = std::sin(th);
  const double bx = 0.5 * (b1.x + b2.x), by = 0.5 * (b1.y + b2.y);
  RelativePose t;
  t.yaw_deg = wrap_deg(rad_to_deg(th));
  t.x = 0.5 * (a1.x + a2.x) - (c * bx - s * by);
  t.y = 0.5 * (a1.y + a2.y) - (s * bx + c * by);
  return t;
}

}  // namespace

std::optional<RelativePose> consensus_pose(const std::vector<BevPoint>& ref,
                                           const std::vector<BevPoint>& unr, const MatX& sim,
                                           const PoseOptions& prm,
                                           const RefinementOptions& refinement,
                                           const RayNoiseModel& noise, double* score_out) {
  if (ref.empty() || unr.empty()) return std::nullopt;
  const double r = prm.consensus_radius_m;
  // Score of a hypothesis: matched inliers weighted by closeness and similarity.
  std::vector<Eigen::Matrix2d> cov_ref, cov_unr, cov_moved;
  MatchCovariances mc;
  if (noise.enabled && noise.consensus_scale_m > 0) {
    for (const auto& p : ref) cov_ref.push_back(ray_noise_covariance(p, noise));
    for (const auto& p : unr) cov_unr.push_back(ray_noise_covariance(p, noise));
    cov_moved.resize(unr.size());
    mc = {&cov_ref, &cov_moved, noise.consensus_scale_m};
  }
  auto score_of = [&](const RelativePose& t, std::vector<Match>* matches) {
    std::vector<BevPoint> moved;
    for (const auto& p : unr) moved.push_back(transform_point(t, p));
    if (mc.scale_m > 0) {
      const Eigen::Matrix2d rot = rotation2(deg_to_rad(t.yaw_deg));
      for (size_t j = 0; j < unr.size(); ++j) cov_moved[j] = rot * cov_unr[j] * rot.transpose();
    }
    auto m = greedy_matches(ref, moved, sim, r, prm.consensus_angle_deg,
                            prm.consensus_min_similarity, mc);
    double score = 0;
    for (const auto& x : m) score += (1.0 - 0.5 * x.dist / r) * (0.5 + sim(x.ref, x.unr));
    if (prm.wearer_hypotheses) {
      // A reference detection at the unregistered camera, an unregistered detection at the
      // reference camera: each counts as one more inlier (the nearest within the radius),
      // and the refinement fits it to the camera centre (index size() = the origin).
      const double rw = prm.wearer_radius_m, ww = prm.wearer_weight;
      const int nr = static_cast<int>(ref.size()), nu = static_cast<int>(unr.size());
      // A wearer is not seen by its own camera, so a detection matched across the two
      // views cannot be one.
      std::vector<char> ref_matched(nr, 0), unr_matched(nu, 0);
      for (const auto& x : m) ref_matched[x.ref] = unr_matched[x.unr] = 1;
      int ia = -1, ib = -1;
      double best_a = rw, best_b = rw;
      for (int i = 0; i < nr; ++i) {
        const double d = std::hypot(ref[i].x - t.x, ref[i].y - t.y);
        if (!ref_matched[i] && d < best_a) best_a = d, ia = i;
      }
      for (int j = 0; j < nu; ++j) {
        const double d = std::hypot(moved[j].x, moved[j].y);
        if (!unr_matched[j] && d < best_b) best_b = d, ib = j;
      }
      if (ia >= 0) {
        score += ww * (1.0 - 0.5 * best_a / rw);
        m.push_back({ia, nu, best_a});
      }
      if (ib >= 0) {
        score += ww * (1.0 - 0.5 * best_b / rw);
        m.push_back({nr, ib, best_b});
      }
    }
    if (matches) *matches = std::move(m);
    return score;
  };
  struct Pair {
    int i, j;
  };
  std::vector<Pair> pairs;
  for (int i = 0; i < static_cast<int>(ref.size()); ++i)
    for (int j = 0; j < static_cast<int>(unr.size()); ++j)
      if (sim(i, j) >= prm.consensus_min_similarity) pairs.push_back({i, j});
  RelativePose best;
  double best_score = -1;
  auto consider = [&](const RelativePose& t) {
    const double s = score_of(t, nullptr);
    if (s > best_score) best_score = s, best = t;
  };
  for (const Pair& p : pairs) consider(pose_from_pair(ref[p.i], unr[p.j]));
  if (prm.wearer_hypotheses) {
    // Cameras are worn by people, who show up in the other views: detection i of the
    // reference may be the unregistered camera's wearer (the camera at i, facing i's face
    // yaw), detection j of the unregistered view the reference camera's wearer; both at once
    // give a rigid fit of the two camera centres whose rotation comes from the positions.
    const BevPoint origin{0, 0, 0};
    for (const BevPoint& a : ref) consider({a.x, a.y, a.yaw_deg});
    for (const BevPoint& b : unr) consider(inverse({b.x, b.y, b.yaw_deg}));
    for (const BevPoint& a : ref)
      for (const BevPoint& b : unr) {
        const double da = std::hypot(a.x, a.y), db = std::hypot(b.x, b.y);
        if (std::min(da, db) < prm.rigid_min_separation_m ||
            std::abs(da - db) > prm.rigid_distance_tolerance_m)
          continue;
        consider(two_point_pose(a, origin, origin, b));
      }
  }
  if (prm.estimator == PoseEstimator::kRigidConsensus) {
    for (size_t p = 0; p < pairs.size(); ++p)
      for (size_t q = p + 1; q < pairs.size(); ++q) {
        const Pair &P = pairs[p], &Q = pairs[q];
        if (P.i == Q.i || P.j == Q.j) continue;
        const BevPoint &a1 = ref[P.i], &a2 = ref[Q.i], &b1 = unr[P.j], &b2 = unr[Q.j];
        const double da = std::hypot(a2.x - a1.x, a2.y - a1.y);
        const double db = std::hypot(b2.x - b1.x, b2.y - b1.y);
        if (std::min(da, db) < prm.rigid_min_separation_m ||
            std::abs(da - db) > prm.rigid_distance_tolerance_m)
          continue;
        const RelativePose t = two_point_pose(a1, a2, b1, b2);
        if (angle_diff_deg(wrap_deg(a1.yaw_deg - b1.yaw_deg), t.yaw_deg) > prm.rigid_angle_deg ||
            angle_diff_deg(wrap_deg(a2.yaw_deg - b2.yaw_deg), t.yaw_deg) > prm.rigid_angle_deg)
          continue;
        consider(t);
      }
  }
  if (best_score < 0) return std::nullopt;
  // Refine on the inliers, re-match, refine again.
  // Wearer matches index one past the end: the other view's camera centre.
  std::vector<BevPoint> ref_ext = ref, unr_ext = unr;
  ref_ext.push_back({0, 0, 0});
  unr_ext.push_back({0, 0, 0});
  for (int round = 0; round < 3; ++round) {
    std::vector<Match> m;
    score_of(best, &m);
    if (m.empty()) break;
    best = refine_pose(best, ref_ext, unr_ext, m, refinement, noise);
  }
  if (score_out) *score_out = score_of(best, nullptr);
  return best;
}

namespace {

// Every view pair by consensus, then Prim's maximum spanning tree from the reference over
// the pairs' inlier scores; a view's pose is the chain of the tree's edges.
std::vector<std::optional<RelativePose>> pose_tree(const FrameObservation& obs,
                                                   const PoseOptions& opt,
                                                   const RefinementOptions& refinement,
                                                   const RayNoiseModel& noise) {
  const int nv = static_cast<int>(obs.views.size());
  std::vector<std::vector<std::optional<RelativePose>>> b_in_a(
      nv, std::vector<std::optional<RelativePose>>(nv));
  std::vector<std::vector<double>> score(nv, std::vector<double>(nv, -1));
  for (int a = 0; a < nv; ++a)
    for (int b = a + 1; b < nv; ++b) {
      double s = -1;
      b_in_a[a][b] = consensus_pose(obs.views[a].points, obs.views[b].points, obs.sim(a, b), opt,
                                    refinement, noise, &s);
      if (!b_in_a[a][b]) continue;
      b_in_a[b][a] = inverse(*b_in_a[a][b]);
      score[a][b] = score[b][a] = s;
    }
  std::vector<std::optional<RelativePose>> pose(nv);
  pose[0] = RelativePose{};
  for (int added = 1; added < nv; ++added) {
    int best_from = -1, best_to = -1;
    double best = 0;  // an edge without inliers joins nothing
    for (int a = 0; a < nv; ++a) {
      if (!pose[a]) continue;
      for (int b = 0; b < nv; ++b)
        if (!pose[b] && b_in_a[a][b] && score[a][b] > best)
          best = score[a][b], best_from = a, best_to = b;
    }
    if (best_to < 0) break;
    pose[best_to] = compose(*pose[best_from], *b_in_a[best_from][best_to]);
  }
  return pose;
}

}  // namespace

std::vector<std::vector<std::pair<int, int>>> split_cluster(
    std::vector<std::pair<int, int>> members, const FrameObservation& obs, double min_similarity) {
  std::vector<std::vector<std::pair<int, int>>> out;
  std::sort(members.begin(), members.end());
  auto has_duplicate = [](const std::vector<std::pair<int, int>>& m) {
    for (size_t k = 1; k < m.size(); ++k)
      if (m[k].first == m[k - 1].first) return true;
    return false;
  };
  while (has_duplicate(members)) {
    // Pivot: the first member of the first non-empty view.
    const auto pivot = members.front();
    std::vector<std::pair<int, int>> cluster = {pivot};
    std::vector<std::pair<int, int>> rest;
    std::map<int, std::vector<std::pair<int, int>>> by_view;
    for (size_t k = 1; k < members.size(); ++k) by_view[members[k].first].push_back(members[k]);
    for (auto& [view, ms] : by_view) {
      if (view == pivot.first) {
        rest.insert(rest.end(), ms.begin(), ms.end());
        continue;
      }
      int best = -1;
      double best_s = -1;
      for (size_t k = 0; k < ms.size(); ++k) {
        const double s = obs.sim(pivot.first, pivot.second, ms[k].first, ms[k].second);
        if (s > best_s) best_s = s, best = static_cast<int>(k);
      }
      for (size_t k = 0; k < ms.size(); ++k) {
        if (static_cast<int>(k) == best && best_s >= min_similarity)
          cluster.push_back(ms[k]);
        else
          rest.push_back(ms[k]);
      }
    }
    out.push_back(cluster);
    std::sort(rest.begin(), rest.end());
    members = rest;
  }
  if (!members.empty()) out.push_back(members);
  return out;
}

namespace {

// Steps 2-3 of register_frame: every detection of a registered view as a node in the
// reference frame, then the clusters of nodes that are one subject.
std::vector<std::vector<int>> match_subjects(const FrameObservation& obs,
                                             const std::vector<std::optional<RelativePose>>& pose,
                                             const MatchingOptions& prm, const RayNoiseModel& noise,
                                             std::vector<Node>& nodes) {
  const int nv = static_cast<int>(obs.views.size());
  // 2. Nodes in the reference frame (views that could not be registered are left out).
  nodes.clear();
  for (int v = 0; v < nv; ++v) {
    if (!pose[v]) continue;
    const Eigen::Matrix2d rot = rotation2(deg_to_rad(pose[v]->yaw_deg));
    for (size_t i = 0; i < obs.views[v].points.size(); ++i) {
      const BevPoint& b = obs.views[v].points[i];
      Node node{v, static_cast<int>(i), transform_point(*pose[v], b)};
      if (noise.enabled) node.cov = rot * ray_noise_covariance(b, noise) * rot.transpose();
      nodes.push_back(node);
    }
  }
  // 3. Candidate pairs across views inside the gates.
  struct Edge {
    int a, b;
    double dist;
  };
  std::vector<Edge> edges;
  for (size_t a = 0; a < nodes.size(); ++a)
    for (size_t b = a + 1; b < nodes.size(); ++b) {
      if (nodes[a].view_index == nodes[b].view_index) continue;
      if (prm.method == MultiViewMatching::kPairwise && nodes[a].view_index != 0) continue;
      const double s =
          obs.sim(nodes[a].view_index, nodes[a].detection, nodes[b].view_index, nodes[b].detection);
      double d;
      if (gates_pass(nodes[a], nodes[b], s, prm, noise, &d))
        edges.push_back(
            {static_cast<int>(a), static_cast<int>(b), d - prm.similarity_weight_m * s});
    }
  std::vector<std::vector<int>> clusters;
  const bool star = nv == 2 || prm.method == MultiViewMatching::kPairwise;
  if (!star && prm.method == MultiViewMatching::kGreedyMerge) {
    std::stable_sort(edges.begin(), edges.end(),
                     [](const Edge& x, const Edge& y) { return x.dist < y.dist; });
    std::vector<std::vector<int>> members(nodes.size());
    for (size_t k = 0; k < nodes.size(); ++k) members[k] = {static_cast<int>(k)};
    UnionFind uf(static_cast<int>(nodes.size()));
    const double spread_m =
        prm.merge_max_spread_m > 0 ? prm.merge_max_spread_m : prm.max_distance_m;
    auto compatible = [&](const std::vector<int>& x, const std::vector<int>& y) {
      for (int a : x)
        for (int b : y) {
          if (nodes[a].view_index == nodes[b].view_index) return false;
          if (std::hypot(nodes[a].p.x - nodes[b].p.x, nodes[a].p.y - nodes[b].p.y) > spread_m)
            return false;
        }
      return true;
    };
    for (const auto& e : edges) {
      const int ra = uf.find(e.a), rb = uf.find(e.b);
      if (ra == rb || !compatible(members[ra], members[rb])) continue;
      uf.unite(ra, rb);
      const int root = uf.find(ra), other = root == ra ? rb : ra;
      members[root].insert(members[root].end(), members[other].begin(), members[other].end());
      members[other].clear();
    }
    for (size_t k = 0; k < nodes.size(); ++k)
      if (!members[k].empty()) clusters.push_back(members[k]);
  } else if (star) {
    // Greedy by ascending distance, one-to-one per view pair.
    std::stable_sort(edges.begin(), edges.end(),
                     [](const Edge& x, const Edge& y) { return x.dist < y.dist; });
    std::vector<std::vector<char>> used(nodes.size(), std::vector<char>(nv, 0));
    UnionFind uf(static_cast<int>(nodes.size()));
    for (const auto& e : edges) {
      const int va = nodes[e.a].view_index, vb = nodes[e.b].view_index;
      if (used[e.a][vb] || used[e.b][va]) continue;
      used[e.a][vb] = used[e.b][va] = 1;
      uf.unite(e.a, e.b);
    }
    std::map<int, std::vector<int>> by_root;
    for (size_t k = 0; k < nodes.size(); ++k)
      by_root[uf.find(static_cast<int>(k))].push_back(static_cast<int>(k));
    for (auto& [r, m] : by_root) clusters.push_back(m);
  } else {
    UnionFind uf(static_cast<int>(nodes.size()));
    for (const auto& e : edges) uf.unite(e.a, e.b);
    std::map<int, std::vector<int>> by_root;
    for (size_t k = 0; k < nodes.size(); ++k)
      by_root[uf.find(static_cast<int>(k))].push_back(static_cast<int>(k));
    std::map<std::pair<int, int>, int> node_of;
    for (size_t k = 0; k < nodes.size(); ++k)
      node_of[{nodes[k].view_index, nodes[k].detection}] = static_cast<int>(k);
    for (auto& [r, m] : by_root) {
      if (prm.method == MultiViewMatching::kNoConstraints) {
        clusters.push_back(m);
        continue;
      }
      std::vector<std::pair<int, int>> members;
      for (int k : m) members.push_back({nodes[k].view_index, nodes[k].detection});
      for (const auto& part : split_cluster(members, obs, prm.min_similarity)) {
        std::vector<int> c;
        for (const auto& vd : part) c.push_back(node_of.at(vd));
        clusters.push_back(c);
      }
    }
  }
  return clusters;
}

// Joint refinement: Gauss-Newton over every non-reference view's pose and every
// multi-member subject's (x, y, yaw) at once, the residuals those of each member against
// its subject (positions / σp, yaws / σθ, the consensus weights). The reference view
// fixes the gauge. Members farther than the consensus radius from their subject's mean
// at the start are outliers (a wrong association) and left out; a view with fewer than
// two inlier members keeps its pose.
std::vector<std::optional<RelativePose>> refine_poses_jointly(
    const FrameObservation& obs, const std::vector<std::optional<RelativePose>>& pose,
    const std::vector<Node>& nodes, const std::vector<std::vector<int>>& clusters,
    const RefinementOptions& opt, double outlier_radius_m, const RayNoiseModel& noise) {
  const int nv = static_cast<int>(obs.views.size());
  struct Residual {
    int view, subject;
    BevPoint in_view;  // the member's LocoNet point in its own ego frame
  };
  std::vector<Residual> res;
  std::vector<BevPoint> subject;  // initial estimates in the reference frame
  for (const auto& c : clusters) {
    if (c.size() < 2) continue;
    double x = 0, y = 0;
    std::vector<double> yaws;
    for (int k : c) x += nodes[k].p.x, y += nodes[k].p.y, yaws.push_back(nodes[k].p.yaw_deg);
    const BevPoint mean{x / c.size(), y / c.size(), circular_mean_deg(yaws)};
    std::vector<Residual> in;
    for (int k : c)
      if (std::hypot(nodes[k].p.x - mean.x, nodes[k].p.y - mean.y) <= outlier_radius_m)
        in.push_back({nodes[k].view_index, static_cast<int>(subject.size()),
                      obs.views[nodes[k].view_index].points[nodes[k].detection]});
    if (in.size() < 2) continue;
    subject.push_back(mean);
    res.insert(res.end(), in.begin(), in.end());
  }
  // Unknowns: 3 per free view, then 3 per subject.
  std::vector<int> count(nv, 0), var(nv, -1);
  for (const auto& r : res) ++count[r.view];
  int n = 0;
  for (int v = 1; v < nv; ++v)
    if (pose[v] && count[v] >= 2) var[v] = n, n += 3;
  const int subject_base = n;
  n += 3 * static_cast<int>(subject.size());
  if (subject_base == 0) return pose;
  std::vector<std::optional<RelativePose>> out = pose;
  std::vector<Eigen::Vector3d> sv;  // subject (x, y, yaw rad)
  for (const auto& p : subject) sv.push_back({p.x, p.y, deg_to_rad(p.yaw_deg)});
  std::vector<Eigen::Vector3d> pv(nv, Eigen::Vector3d::Zero());  // view (yaw rad, x, y)
  for (int v = 1; v < nv; ++v)
    if (pose[v]) pv[v] = {deg_to_rad(pose[v]->yaw_deg), pose[v]->x, pose[v]->y};
  const double wp = 1.0 / opt.sigma_pos_m;
  const double wa = 1.0 / deg_to_rad(opt.sigma_yaw_deg);
  for (int it = 0; it < 20; ++it) {
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
    for (const auto& r : res) {
      const Eigen::Vector3d& p = pv[r.view];
      const double c = std::cos(p(0)), s = std::sin(p(0));
      const BevPoint& b = r.in_view;
      const int jv = var[r.view], js = subject_base + 3 * r.subject;
      // Residuals: R b + t - s_xy (2), wrap(β + θ - ψ) (1); J wrt (θ, tx, ty) and s.
      const double rx = c * b.x - s * b.y + p(1) - sv[r.subject](0);
      const double ry = s * b.x + c * b.y + p(2) - sv[r.subject](1);
      const double ra = std::remainder(deg_to_rad(b.yaw_deg) + p(0) - sv[r.subject](2), 2 * kPi);
      const double rows[3][7] = {// dθ, dtx, dty, dsx, dsy, dψ, value
                                 {-s * b.x - c * b.y, 1, 0, -1, 0, 0, rx},
                                 {c * b.x - s * b.y, 0, 1, 0, -1, 0, ry},
                                 {1, 0, 0, 0, 0, -1, ra}};
      // Weight of the three residuals: diagonal, or the member's ray noise rotated into
      // the reference frame for the two position rows.
      Eigen::Matrix3d w = Eigen::Vector3d(wp * wp, wp * wp, wa * wa).asDiagonal();
      if (noise.enabled) {
        const Eigen::Matrix2d rot = rotation2(p(0));
        w.topLeftCorner<2, 2>() =
            (rot * ray_noise_covariance(b, noise) * rot.transpose()).inverse();
      }
      int idx[6];
      Eigen::Matrix<double, 3, 6> jac = Eigen::Matrix<double, 3, 6>::Zero();
      int m = 0;
      if (jv >= 0)
        for (int k = 0; k < 3; ++k, ++m) {
          idx[m] = jv + k;
          for (int q = 0; q < 3; ++q) jac(q, m) = rows[q][k];
        }
      for (int k = 0; k < 3; ++k, ++m) {
        idx[m] = js + k;
        for (int q = 0; q < 3; ++q) jac(q, m) = rows[q][3 + k];
      }
      const Eigen::Vector3d value(rows[0][6], rows[1][6], rows[2][6]);
      const Eigen::Matrix<double, 6, 6> hj = jac.transpose() * w * jac;
      const Eigen::Matrix<double, 6, 1> gj = jac.transpose() * w * value;
      for (int a = 0; a < m; ++a) {
        g(idx[a]) += gj(a);
        for (int bb = 0; bb < m; ++bb) H(idx[a], idx[bb]) += hj(a, bb);
      }
    }
    H.diagonal().array() += 1e-9;  // a subject seen only by fixed views is still determined
    const Eigen::VectorXd step = -H.ldlt().solve(g);
    if (!step.allFinite()) return pose;
    for (int v = 1; v < nv; ++v)
      if (var[v] >= 0) pv[v] += step.segment<3>(var[v]);
    for (size_t k = 0; k < sv.size(); ++k) sv[k] += step.segment<3>(subject_base + 3 * k);
    if (step.norm() < 1e-9) break;
  }
  for (int v = 1; v < nv; ++v)
    if (var[v] >= 0) out[v] = RelativePose{pv[v](1), pv[v](2), wrap_deg(rad_to_deg(pv[v](0)))};
  return out;
}

}  // namespace

FrameRegistration register_frame(const FrameObservation& obs, const RegistrationParams& params) {
  CSRD_CHECK(params.check().empty(), "registration parameters: " + params.check());
  FrameRegistration reg;
  const int nv = static_cast<int>(obs.views.size());
  if (nv == 0) return reg;
  const PoseOptions& po = params.pose;
  const RayNoiseModel& noise = params.ray_noise;
  MatchingOptions matching = params.matching;
  if (nv > 2 && matching.multiview_min_similarity >= 0)
    matching.min_similarity = matching.multiview_min_similarity;
  // 1. Cameras: every view against the reference (index 0), or along the pose tree.
  const bool truth = po.estimator == PoseEstimator::kTruth;
  const bool tree = po.pose_tree && po.estimator != PoseEstimator::kSam && !truth && nv > 2;
  std::vector<std::optional<RelativePose>> pose =
      tree ? pose_tree(obs, po, params.refinement, noise)
           : std::vector<std::optional<RelativePose>>(nv);
  pose[0] = RelativePose{};
  for (int v = 1; v < nv && !tree; ++v) {
    if (truth) {
      const auto it = obs.true_cameras.find(obs.views[v].view);
      CSRD_CHECK(it != obs.true_cameras.end(), "kTruth without the annotated camera of a view");
      pose[v] = it->second;
      continue;
    }
    Rng rng = Rng::stream({po.seed, static_cast<uint64_t>(obs.frame), static_cast<uint64_t>(v)});
    const auto& ref = obs.views[0].points;
    const auto& unr = obs.views[v].points;
    pose[v] = po.estimator != PoseEstimator::kSam
                  ? consensus_pose(ref, unr, obs.sim(0, v), po, params.refinement, noise)
                  : sam_pose(ref, unr, obs.sim(0, v), po, rng);
  }
  // 2-3. Subjects: nodes in the reference frame, clusters; optionally refine all poses
  // jointly against the clusters and match again (outliers: beyond the consensus radius).
  std::vector<Node> nodes;
  std::vector<std::vector<int>> clusters = match_subjects(obs, pose, matching, noise, nodes);
  for (int round = 0; nv > 2 && !truth && round < params.refinement.joint_rounds; ++round) {
    pose = refine_poses_jointly(obs, pose, nodes, clusters, params.refinement,
                                po.consensus_radius_m, noise);
    clusters = match_subjects(obs, pose, matching, noise, nodes);
  }
  for (int v = 1; v < nv; ++v)
    if (pose[v]) reg.cameras[obs.views[v].view] = *pose[v];
  // 4. Fusion; subjects ordered by their representative.
  for (const auto& c : clusters)
    reg.subjects.push_back(
        fuse(c, nodes, obs, params.fusion.method == SubjectFusion::kMean, noise.enabled));
  std::sort(reg.subjects.begin(), reg.subjects.end(),
            [](const RegisteredSubject& a, const RegisteredSubject& b) {
              return a.members.front() < b.members.front();
            });
  return reg;
}

namespace {

// Collects the first failing condition as "<field> must be <expected>".
struct Checker {
  std::string why;
  void require(bool ok, const char* field, const char* expected) {
    if (why.empty() && !ok) why = std::string(field) + " must be " + expected;
  }
};

}  // namespace

std::string RayNoiseModel::check() const {
  Checker c;
  c.require(floor_m > 0, "floor_m", "> 0");
  c.require(along_per_m >= 0, "along_per_m", ">= 0");
  c.require(cross_per_m >= 0, "cross_per_m", ">= 0");
  c.require(match_scale_m >= 0, "match_scale_m", ">= 0");
  c.require(consensus_scale_m >= 0, "consensus_scale_m", ">= 0");
  return c.why;
}

std::string ObservationOptions::check() const {
  Checker c;
  c.require(crop_facing_weight >= 0, "crop_facing_weight", ">= 0");
  return c.why;
}

std::string PoseOptions::check() const {
  Checker c;
  c.require(top_k >= 1, "top_k", ">= 1");
  c.require(consensus_radius_m > 0, "consensus_radius_m", "> 0");
  c.require(consensus_angle_deg >= 0 && consensus_angle_deg <= 180, "consensus_angle_deg",
            "in [0, 180]");
  c.require(consensus_min_similarity >= -1 && consensus_min_similarity <= 1,
            "consensus_min_similarity", "in [-1, 1]");
  c.require(rigid_distance_tolerance_m >= 0, "rigid_distance_tolerance_m", ">= 0");
  c.require(rigid_min_separation_m >= 0, "rigid_min_separation_m", ">= 0");
  c.require(rigid_angle_deg >= 0 && rigid_angle_deg <= 180, "rigid_angle_deg", "in [0, 180]");
  c.require(wearer_radius_m > 0, "wearer_radius_m", "> 0");
  c.require(wearer_weight >= 0, "wearer_weight", ">= 0");
  return c.why;
}

std::string RefinementOptions::check() const {
  Checker c;
  c.require(sigma_pos_m > 0, "sigma_pos_m", "> 0");
  c.require(sigma_yaw_deg > 0, "sigma_yaw_deg", "> 0");
  c.require(joint_rounds >= 0, "joint_rounds", ">= 0");
  return c.why;
}

std::string MatchingOptions::check() const {
  Checker c;
  c.require(max_distance_m >= 0, "max_distance_m", ">= 0");
  c.require(min_similarity >= -1 && min_similarity <= 1, "min_similarity", "in [-1, 1]");
  c.require(max_angle_deg >= 0 && max_angle_deg <= 180, "max_angle_deg", "in [0, 180]");
  c.require(similarity_weight_m >= 0, "similarity_weight_m", ">= 0");
  c.require(multiview_min_similarity <= 1, "multiview_min_similarity", "<= 1 (< 0: off)");
  return c.why;
}

std::string RegistrationParams::check() const {
  const std::pair<const char*, std::string> stages[] = {{"observation", observation.check()},
                                                        {"pose", pose.check()},
                                                        {"refinement", refinement.check()},
                                                        {"matching", matching.check()},
                                                        {"ray_noise", ray_noise.check()}};
  for (const auto& [stage, why] : stages)
    if (!why.empty()) return std::string(stage) + "/" + why;
  return "";
}

}  // namespace csrd
