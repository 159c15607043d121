// csrd_make_humans: writes the base humanoids shipped in assets/humans/ as skinned glTF
// files (Mixamo joint names, Y up, facing +Z, meters). Run by hand when the geometry
// changes; the generated files are committed, so the build never runs this.
//
//   csrd_make_humans [output_dir]        (default: <repo>/assets/humans)
//
// Geometry is authored in the csrd body frame (x forward, y the person's left, z up)
// because anatomy is easier to think about there, and converted to glTF axes on write.
#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "assets/mixamo_skeleton.h"

namespace csrd {
namespace {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
constexpr double kPi = 3.14159265358979323846;

double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// Up to 4 joint influences; helpers build them from a few (joint, weight) terms.
struct Weights {
  std::vector<std::pair<int, double>> terms;
  static Weights one(int j) { return Weights{{{j, 1.0}}}; }
  Weights mixed(const Weights& other, double t) const {
    Weights out;
    for (const auto& [j, w] : terms) out.terms.push_back({j, w * (1.0 - t)});
    for (const auto& [j, w] : other.terms) out.terms.push_back({j, w * t});
    return out;
  }
};
using WeightFn = std::function<Weights(const Vec3&)>;

struct Part {
  Part(std::string name, const Vec3& base_color) : material(std::move(name)), color(base_color) {}
  std::string material;
  Eigen::Vector3d color;  // linear base colour, the default when no appearance is set
  std::vector<Vec3> pos, nrm;
  std::vector<Vec2> uv;
  std::vector<std::array<uint8_t, 4>> joints;
  std::vector<std::array<float, 4>> weights;
  std::vector<uint32_t> idx;

  uint32_t add_vertex(const Vec3& p, const Vec2& t, const WeightFn& wfn) {
    pos.push_back(p);
    uv.push_back(t);
    std::map<int, double> acc;
    for (const auto& [j, w] : wfn(p).terms) acc[j] += w;
    std::vector<std::pair<double, int>> sorted;
    for (const auto& [j, w] : acc)
      if (w > 1e-4) sorted.push_back({w, j});
    std::sort(sorted.rbegin(), sorted.rend());
    if (sorted.size() > 4) sorted.resize(4);
    double sum = 0;
    for (const auto& s : sorted) sum += s.first;
    std::array<uint8_t, 4> js{0, 0, 0, 0};
    std::array<float, 4> ws{0, 0, 0, 0};
    for (size_t k = 0; k < sorted.size(); ++k) {
      js[k] = static_cast<uint8_t>(sorted[k].second);
      ws[k] = static_cast<float>(sorted[k].first / sum);
    }
    joints.push_back(js);
    weights.push_back(ws);
    return static_cast<uint32_t>(pos.size() - 1);
  }
  // Adds a triangle facing away from `inside` (skips degenerate ones at poles).
  void add_triangle(uint32_t a, uint32_t b, uint32_t c, const Vec3& inside) {
    const Vec3 n = (pos[b] - pos[a]).cross(pos[c] - pos[a]);
    if (n.norm() < 1e-10) return;
    if (n.dot(pos[a] - inside) < 0) std::swap(b, c);
    idx.insert(idx.end(), {a, b, c});
  }
  // Smooth normals: area-weighted face normals, shared by vertices at equal positions
  // so UV seams and poles stay smooth.
  void compute_normals() {
    nrm.assign(pos.size(), Vec3::Zero());
    for (size_t t = 0; t + 2 < idx.size(); t += 3) {
      const Vec3 n = (pos[idx[t + 1]] - pos[idx[t]]).cross(pos[idx[t + 2]] - pos[idx[t]]);
      for (int k = 0; k < 3; ++k) nrm[idx[t + k]] += n;
    }
    // (Eigen vectors are not zeroed by default construction, so insert explicitly.)
    std::map<std::array<double, 3>, Vec3> welded;
    for (size_t v = 0; v < pos.size(); ++v) {
      auto it =
          welded.emplace(std::array<double, 3>{pos[v].x(), pos[v].y(), pos[v].z()}, Vec3::Zero())
              .first;
      it->second += nrm[v];
    }
    for (size_t v = 0; v < pos.size(); ++v) {
      const Vec3 n = welded.at({pos[v].x(), pos[v].y(), pos[v].z()});
      nrm[v] = n.norm() > 0 ? n.normalized() : Vec3::UnitZ();
    }
  }
};

// ---- skeleton ------------------------------------------------------------------------

struct Skeleton {
  std::array<Vec3, kNumMixamoJoints> pos;
  std::array<Vec3, kNumMixamoJoints> seg_end;  // end of each joint's bone segment
};

// Projects p on the chain of bones and blends smoothly (over +-blend_m) across joints.
Weights chain_weights(const Skeleton& sk, const std::vector<int>& chain, const Vec3& p,
                      double blend_m) {
  int best = 0;
  double best_d = 1e9, best_s = 0, best_len = 1;
  for (size_t k = 0; k < chain.size(); ++k) {
    const Vec3 a = sk.pos[chain[k]], b = sk.seg_end[chain[k]];
    const double len = (b - a).norm();
    const double s = std::clamp((p - a).dot(b - a) / (len * len), 0.0, 1.0) * len;
    const double d = (p - (a + (b - a) * (s / len))).norm();
    if (d < best_d - 1e-9) {
      best_d = d, best = static_cast<int>(k), best_s = s, best_len = len;
    }
  }
  Weights w = Weights::one(chain[best]);
  if (best > 0 && best_s < blend_m) {
    const double t = 0.5 - 0.5 * smoothstep(0.0, blend_m, best_s);
    w = w.mixed(Weights::one(chain[best - 1]), t);
  } else if (best + 1 < static_cast<int>(chain.size()) && best_len - best_s < blend_m) {
    const double t = 0.5 - 0.5 * smoothstep(0.0, blend_m, best_len - best_s);
    w = w.mixed(Weights::one(chain[best + 1]), t);
  }
  return w;
}

// ---- surfaces ------------------------------------------------------------------------

// A swept surface: superelliptic rings along a path, radii a (along e1) and b (along e2).
struct LoftKey {
  Vec3 c;
  double a, b;
};

struct LoftOptions {
  Vec3 ref = Vec3::UnitX();  // e1 = ref made perpendicular to the path
  int ring = 24;
  int subdiv = 4;  // rows between keys
  double exponent = 2.0;
  double cap_start = 1.0, cap_end = 1.0;  // dome depth in radii; 0 = open end
  bool v_is_height = false;               // v = z (horizontal stripes on the torso)
  int cap_rows = 3;                       // rings per dome cap
};

template <typename T>
T catmull_rom(const T& p0, const T& p1, const T& p2, const T& p3, double t) {
  const double t2 = t * t, t3 = t2 * t;
  return 0.5 * ((2.0 * p1) + (-1.0 * p0 + p2) * t + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t2 +
                (-1.0 * p0 + 3.0 * p1 - 3.0 * p2 + p3) * t3);
}

void add_loft(Part& part, const std::vector<LoftKey>& keys, const LoftOptions& opt,
              const WeightFn& wfn) {
  // Resample the keys smoothly.
  struct Row {
    Vec3 c;
    double a, b;
  };
  std::vector<Row> rows;
  const int n = static_cast<int>(keys.size());
  for (int i = 0; i + 1 < n; ++i) {
    const LoftKey& k0 = keys[std::max(i - 1, 0)];
    const LoftKey& k1 = keys[i];
    const LoftKey& k2 = keys[i + 1];
    const LoftKey& k3 = keys[std::min(i + 2, n - 1)];
    for (int s = 0; s < opt.subdiv; ++s) {
      const double t = static_cast<double>(s) / opt.subdiv;
      rows.push_back({catmull_rom(k0.c, k1.c, k2.c, k3.c, t),
                      std::max(0.002, catmull_rom(k0.a, k1.a, k2.a, k3.a, t)),
                      std::max(0.002, catmull_rom(k0.b, k1.b, k2.b, k3.b, t))});
    }
  }
  rows.push_back({keys.back().c, keys.back().a, keys.back().b});
  // Tangents and frames.
  const int nr = static_cast<int>(rows.size());
  std::vector<Vec3> tangent(nr);
  for (int i = 0; i < nr; ++i) {
    tangent[i] = (rows[std::min(i + 1, nr - 1)].c - rows[std::max(i - 1, 0)].c).normalized();
  }
  // Dome caps: extra rows beyond each end that close the surface.
  struct Ring {
    Vec3 c, t;
    double a, b;
  };
  std::vector<Ring> rings;
  const int cap_rows = std::max(1, opt.cap_rows);
  auto add_cap = [&](const Row& r, const Vec3& t, double depth, bool start) {
    for (int k = 0; k < cap_rows; ++k) {
      const int kk = start ? cap_rows - k : k + 1;
      const double alpha = 0.5 * kPi * kk / cap_rows;
      const double off = depth * std::min(r.a, r.b) * std::sin(alpha) * (start ? -1.0 : 1.0);
      const double s = std::cos(alpha);
      rings.push_back({r.c + t * off, t, r.a * s, r.b * s});
    }
  };
  if (opt.cap_start > 0) add_cap(rows.front(), tangent.front(), opt.cap_start, true);
  for (int i = 0; i < nr; ++i) rings.push_back({rows[i].c, tangent[i], rows[i].a, rows[i].b});
  if (opt.cap_end > 0) add_cap(rows.back(), tangent.back(), opt.cap_end, false);

  const int K = opt.ring;
  const double e = 2.0 / opt.exponent;
  std::vector<uint32_t> prev;
  double v_len = 0.0;
  for (size_t i = 0; i < rings.size(); ++i) {
    const Ring& r = rings[i];
    const Vec3 e1 = (opt.ref - opt.ref.dot(r.t) * r.t).normalized();
    const Vec3 e2 = r.t.cross(e1);
    if (i > 0) v_len += (r.c - rings[i - 1].c).norm();
    const double perimeter = kPi * (r.a + r.b);
    std::vector<uint32_t> cur;
    for (int j = 0; j <= K; ++j) {
      const double th = 2.0 * kPi * (j % K) / K;
      const double c = std::cos(th), s = std::sin(th);
      const double x = r.a * std::copysign(std::pow(std::abs(c), e), c);
      const double y = r.b * std::copysign(std::pow(std::abs(s), e), s);
      const Vec3 p = r.c + x * e1 + y * e2;
      const double v = opt.v_is_height ? p.z() : v_len;
      cur.push_back(part.add_vertex(p, Vec2(perimeter * j / K, v), wfn));
    }
    if (!prev.empty()) {
      for (int j = 0; j < K; ++j) {
        part.add_triangle(prev[j], prev[j + 1], cur[j + 1], r.c);
        part.add_triangle(prev[j], cur[j + 1], cur[j], r.c);
      }
    }
    prev = cur;
  }
}

// Ellipsoid (or a patch of it): local axes are the columns of `axes`; the pole is axis
// 3, azimuth 0 is axis 1. theta_max(phi) cuts a cap (hairline, hat rim).
void add_ellipsoid(Part& part, const Vec3& c, const Mat3& axes, const Vec3& radii,
                   const WeightFn& wfn, int nlat = 16, int nlon = 24,
                   const std::function<double(double)>& theta_max = nullptr,
                   double exponent = 2.0) {
  const double e = 2.0 / exponent;
  auto spow = [e](double x) { return std::copysign(std::pow(std::abs(x), e), x); };
  std::vector<uint32_t> prev;
  const double mean_r = radii.mean();
  for (int i = 0; i <= nlat; ++i) {
    std::vector<uint32_t> cur;
    for (int j = 0; j <= nlon; ++j) {
      const double phi = 2.0 * kPi * (j % nlon) / nlon;
      const double tmax = theta_max ? theta_max(phi) : kPi;
      const double th = tmax * i / nlat;
      const Vec3 d(spow(std::sin(th)) * spow(std::cos(phi)),
                   spow(std::sin(th)) * spow(std::sin(phi)), spow(std::cos(th)));
      const Vec3 p = c + axes * d.cwiseProduct(radii);
      cur.push_back(part.add_vertex(p, Vec2(phi * mean_r, th * mean_r), wfn));
    }
    if (!prev.empty()) {
      for (int j = 0; j < nlon; ++j) {
        part.add_triangle(prev[j], prev[j + 1], cur[j + 1], c);
        part.add_triangle(prev[j], cur[j + 1], cur[j], c);
      }
    }
    prev = cur;
  }
}

Mat3 axes_of(const Vec3& a1, const Vec3& a2, const Vec3& a3) {
  Mat3 m;
  m.col(0) = a1.normalized();
  m.col(1) = a2.normalized();
  m.col(2) = a3.normalized();
  return m;
}

// ---- the humanoid --------------------------------------------------------------------

struct BaseSpec {
  std::string name;
  bool broad;
  bool long_hair;
};

struct Build {
  double shoulder_y;  // shoulder joint lateral offset
  double chest_w, chest_d, waist_w, waist_d, hip_w, hip_d;
  double limb;  // limb thickness scale
};

Skeleton make_skeleton(const Build& b) {
  Skeleton sk;
  sk.pos.fill(Vec3::Zero());
  sk.seg_end.fill(Vec3::Zero());
  auto& p = sk.pos;
  p[kMxHips] = {0.0, 0.0, 0.98};
  p[kMxSpine] = {-0.005, 0.0, 1.08};
  p[kMxSpine1] = {-0.01, 0.0, 1.20};
  p[kMxSpine2] = {-0.01, 0.0, 1.32};
  p[kMxNeck] = {-0.015, 0.0, 1.49};
  p[kMxHead] = {-0.005, 0.0, 1.60};
  p[kMxHeadTopEnd] = {-0.005, 0.0, 1.75};
  // A-pose: upper arms 45 degrees below horizontal, slightly forward.
  for (int side : {1, -1}) {
    const bool left = side > 0;
    const Vec3 dir = Vec3(0.05, side * std::cos(kPi / 4), -std::sin(kPi / 4)).normalized();
    const int sh = left ? kMxLeftShoulder : kMxRightShoulder;
    const int arm = left ? kMxLeftArm : kMxRightArm;
    const int fore = left ? kMxLeftForeArm : kMxRightForeArm;
    const int hand = left ? kMxLeftHand : kMxRightHand;
    p[sh] = {-0.01, side * 0.05, 1.44};
    p[arm] = {-0.015, side * b.shoulder_y, 1.43};
    p[fore] = p[arm] + 0.285 * dir;
    p[hand] = p[fore] + 0.255 * dir;
    sk.seg_end[hand] = p[hand] + 0.17 * dir;
    const int up = left ? kMxLeftUpLeg : kMxRightUpLeg;
    const int leg = left ? kMxLeftLeg : kMxRightLeg;
    const int foot = left ? kMxLeftFoot : kMxRightFoot;
    const int toe = left ? kMxLeftToeBase : kMxRightToeBase;
    p[up] = {0.0, side * 0.09, 0.92};
    p[leg] = {0.01, side * 0.095, 0.50};
    p[foot] = {-0.01, side * 0.10, 0.085};
    p[toe] = {0.12, side * 0.105, 0.025};
    sk.seg_end[toe] = {0.20, side * 0.105, 0.02};
  }
  const auto& parents = mixamo_joint_parents();
  for (int j = 0; j < kNumMixamoJoints; ++j) {
    for (int c = 0; c < kNumMixamoJoints; ++c) {
      // The bone of a joint ends at its (first) child in the chain.
      if (parents[c] == j && sk.seg_end[j].isZero()) {
        if (j == kMxSpine2 && c != kMxNeck) continue;
        if (j == kMxHips && c != kMxSpine) continue;
        sk.seg_end[j] = p[c];
      }
    }
  }
  sk.seg_end[kMxHeadTopEnd] = p[kMxHeadTopEnd] + Vec3(0, 0, 0.01);
  return sk;
}

struct Human {
  Skeleton skeleton;
  std::vector<Part> parts;
};

Human make_human(const BaseSpec& spec) {
  const Build b = spec.broad ? Build{0.195, 0.178, 0.118, 0.158, 0.106, 0.165, 0.108, 1.08}
                             : Build{0.172, 0.150, 0.108, 0.128, 0.094, 0.156, 0.100, 0.93};
  Build bb = b;
  if (spec.long_hair) {  // a slightly more feminine silhouette for the long-haired bases
    bb.shoulder_y -= 0.008, bb.chest_w -= 0.008, bb.waist_w -= 0.01, bb.hip_w += 0.012;
    bb.chest_d += 0.008;
  }
  const Skeleton sk = make_skeleton(bb);
  const double L = bb.limb;

  Part skin("skin", {0.62, 0.42, 0.32}), hair("hair", {0.05, 0.035, 0.025});
  Part upper("upper", {0.05, 0.08, 0.2}), lower("lower", {0.1, 0.1, 0.12});
  Part shoes("shoes", {0.03, 0.03, 0.03}), eyes("eyes", {0.02, 0.015, 0.01});
  Part hat("hat", {0.5, 0.05, 0.05}), bag("bag", {0.05, 0.05, 0.05});
  Part trim("trim", {0.7, 0.7, 0.68});
  // Fixed-colour face details (material names no body-part keyword matches, so they
  // keep these colours): the whites of the eyes and the lips.
  Part sclera("sclera", {0.72, 0.7, 0.66}), lips("lips", {0.16, 0.05, 0.045});

  const std::vector<int> spine = {kMxHips, kMxSpine, kMxSpine1, kMxSpine2, kMxNeck, kMxHead};
  const Vec3 X = Vec3::UnitX(), Y = Vec3::UnitY(), Z = Vec3::UnitZ();
  auto head_w = [](const Vec3&) { return Weights::one(kMxHead); };

  // Torso (shirt): superelliptic rings from the hem up to the neck base; the
  // shoulders blend into the arms, so lowering the arms drags the shoulder line.
  {
    const double sy = bb.shoulder_y;
    std::vector<LoftKey> keys = {
        {{0.0, 0, 0.925}, bb.hip_d + 0.02, bb.hip_w + 0.02},
        {{0.003, 0, 1.0}, bb.hip_d + 0.01, bb.hip_w + 0.01},
        {{0.005, 0, 1.06}, bb.waist_d + 0.008, bb.waist_w + 0.01},
        {{0.01, 0, 1.13}, bb.waist_d + 0.01, bb.waist_w + 0.012},
        {{0.012, 0, 1.24}, bb.chest_d, bb.chest_w},
        {{0.005, 0, 1.34}, bb.chest_d, bb.chest_w + 0.012},
        {{-0.01, 0, 1.41}, bb.chest_d - 0.008, sy + 0.03},
        {{-0.015, 0, 1.455}, bb.chest_d - 0.022, sy + 0.0},
        {{-0.015, 0, 1.485}, 0.07, 0.09},
        {{-0.015, 0, 1.505}, 0.055, 0.058},
    };
    LoftOptions o;
    o.ref = X, o.ring = 24, o.subdiv = 2, o.exponent = 2.6, o.cap_start = 0, o.cap_end = 0;
    o.v_is_height = true;
    auto torso_w = [&](const Vec3& p) {
      Weights w = chain_weights(sk, spine, p, 0.06);
      const int arm = p.y() > 0 ? kMxLeftArm : kMxRightArm;
      const double t =
          0.55 * smoothstep(1.32, 1.43, p.z()) * smoothstep(0.55 * sy, 0.95 * sy, std::abs(p.y()));
      return w.mixed(Weights::one(arm), t);
    };
    add_loft(upper, keys, o, torso_w);

    // The front of the shirt, so a garment's front reads differently from its back: a V
    // neckline (skin) and below it a panel down the centre front (trim: placket, zip or the
    // shirt under an open jacket; identities without trim show a plain front). Both ride
    // just outside the torso's centre-front line, sampled from the same spline.
    auto front_at = [&](double z) {
      for (size_t i = 0; i + 1 < keys.size(); ++i) {
        const LoftKey &k0 = keys[i > 0 ? i - 1 : 0], &k1 = keys[i], &k2 = keys[i + 1];
        const LoftKey& k3 = keys[std::min(i + 2, keys.size() - 1)];
        if (z > k2.c.z()) continue;
        // Invert the spline's z by bisection (z rises monotonically along the torso keys).
        double lo = 0, hi = 1;
        for (int it = 0; it < 40; ++it) {
          const double mid = 0.5 * (lo + hi);
          (catmull_rom(k0.c, k1.c, k2.c, k3.c, mid).z() < z ? lo : hi) = mid;
        }
        const Vec3 c = catmull_rom(k0.c, k1.c, k2.c, k3.c, lo);
        const double a = catmull_rom(k0.a, k1.a, k2.a, k3.a, lo);
        return Vec3(c.x() + a, 0, z);
      }
      return Vec3(keys.back().c.x() + keys.back().a, 0, z);
    };
    const double v_bottom = 1.375, v_top = 1.462;
    std::vector<LoftKey> neckline, panel;
    for (double z = v_bottom; z <= v_top + 1e-9; z += (v_top - v_bottom) / 6) {
      const double t = (z - v_bottom) / (v_top - v_bottom);
      neckline.push_back({front_at(z) + Vec3(0.004, 0, 0), 0.004, 0.004 + 0.05 * t});
    }
    for (double z = 0.935; z <= v_bottom + 0.012; z += 0.025) {
      panel.push_back({front_at(z) + Vec3(0.003, 0, 0), 0.003, 0.034});
    }
    LoftOptions f;
    f.ref = X, f.ring = 12, f.subdiv = 1, f.exponent = 4.0, f.cap_start = 0, f.cap_end = 0;
    f.v_is_height = true;
    add_loft(skin, neckline, f, torso_w);
    add_loft(trim, panel, f, torso_w);
  }
  // Pelvis (trousers): from under the shirt to the crotch; the sides blend into the thighs.
  {
    std::vector<LoftKey> keys = {
        {{0.0, 0, 1.05}, bb.waist_d - 0.006, bb.waist_w - 0.006},
        {{0.0, 0, 0.97}, bb.hip_d - 0.006, bb.hip_w - 0.006},
        {{-0.005, 0, 0.89}, bb.hip_d, bb.hip_w},
        {{-0.005, 0, 0.82}, bb.hip_d - 0.02, bb.hip_w - 0.03},
        {{0.0, 0, 0.78}, 0.05, 0.06},
    };
    LoftOptions o;
    o.ref = X, o.ring = 24, o.subdiv = 2, o.exponent = 2.3, o.cap_start = 0.05, o.cap_end = 0.6;
    o.v_is_height = true;
    add_loft(lower, keys, o, [&](const Vec3& p) {
      const int up = p.y() > 0 ? kMxLeftUpLeg : kMxRightUpLeg;
      const double t = 0.6 * smoothstep(0.93, 0.80, p.z()) * smoothstep(0.0, 0.07, std::abs(p.y()));
      return chain_weights(sk, spine, p, 0.06).mixed(Weights::one(up), t);
    });
  }
  // Neck.
  add_loft(skin,
           {{{-0.02, 0, 1.44}, 0.05, 0.055},
            {{-0.015, 0, 1.52}, 0.047, 0.05},
            {{-0.005, 0, 1.60}, 0.05, 0.052}},
           LoftOptions{X, 12, 2, 2.0, 0, 0, false},
           [&](const Vec3& p) { return chain_weights(sk, spine, p, 0.04); });

  // Head: skull, jaw, nose, ears, eyes, brows.
  const Vec3 hc(0.0, 0, 1.638);
  const Vec3 hr(0.098, 0.079, 0.113);
  add_ellipsoid(skin, hc, axes_of(-X, Y, Z), hr, head_w, 14, 24);
  add_ellipsoid(skin, {0.03, 0, 1.575}, axes_of(-X, Y, Z), {0.068, 0.062, 0.058}, head_w, 8, 16);
  {
    const Mat3 tilt = Eigen::AngleAxisd(-0.35, Y).toRotationMatrix();
    add_ellipsoid(skin, {0.093, 0, 1.617}, tilt * axes_of(-X, Y, Z), {0.02, 0.014, 0.028}, head_w,
                  6, 8);
  }
  for (int side : {1, -1}) {
    add_ellipsoid(skin, {-0.008, side * 0.077, 1.628}, axes_of(-X, Y, Z), {0.024, 0.013, 0.033},
                  head_w, 6, 8);
    // An eye: the white, wider than tall, and the iris standing slightly out of it, so
    // a face shows two dark dots on light patches at any skin tone.
    add_ellipsoid(sclera, {0.08, side * 0.034, 1.648}, axes_of(-X, Y, Z), {0.011, 0.017, 0.0085},
                  head_w, 4, 10);
    add_ellipsoid(eyes, {0.0835, side * 0.034, 1.648}, axes_of(-X, Y, Z), {0.0095, 0.0085, 0.008},
                  head_w, 4, 8);
    add_ellipsoid(hair, {0.087, side * 0.036, 1.666}, axes_of(-X, Y, Z), {0.007, 0.022, 0.0055},
                  head_w, 4, 6);
  }
  // Mouth: a dark lip line on the front of the jaw, between nose and chin.
  add_ellipsoid(lips, {0.0935, 0, 1.58}, axes_of(-X, Y, Z), {0.0065, 0.021, 0.0055}, head_w, 4, 10);
  // Hair: a shell over the skull whose edge is the hairline: low at the nape, above the
  // ears at the sides, high on the forehead (so front and back of the head differ).
  {
    const double back = spec.long_hair ? 0.80 : 0.64, side = spec.long_hair ? 0.56 : 0.45;
    const double front = spec.long_hair ? 0.30 : 0.31;
    auto tmax = [=](double phi) {
      const double c = std::cos(phi);  // +1 back, -1 front
      return kPi * (c >= 0 ? side + (back - side) * c : side + (side - front) * c);
    };
    const double th = spec.long_hair ? 0.016 : 0.011;
    add_ellipsoid(hair, hc + Vec3(-0.004, 0, 0.004), axes_of(-X, Y, Z),
                  hr + Vec3(th, th, th + 0.004), head_w, 10, 20, tmax);
    if (spec.long_hair) {
      // Ponytail hanging from the back of the head, with a tie.
      const Vec3 root(-0.105, 0, 1.66);
      add_loft(hair,
               {{root + Vec3(0.02, 0, 0), 0.03, 0.03},
                {root + Vec3(-0.03, 0, -0.03), 0.032, 0.034},
                {root + Vec3(-0.045, 0, -0.11), 0.03, 0.032},
                {root + Vec3(-0.04, 0, -0.20), 0.024, 0.026},
                {root + Vec3(-0.03, 0, -0.27), 0.012, 0.014}},
               LoftOptions{Y, 8, 2, 2.0, 0.5, 1.0, false}, head_w);
    }
  }
  // Arms: sleeve over the upper arm, skin from inside the sleeve to the wrist, hand.
  for (int side : {1, -1}) {
    const bool left = side > 0;
    const int sh = left ? kMxLeftShoulder : kMxRightShoulder;
    const int arm = left ? kMxLeftArm : kMxRightArm;
    const int fore = left ? kMxLeftForeArm : kMxRightForeArm;
    const int hand = left ? kMxLeftHand : kMxRightHand;
    const Vec3 a = sk.pos[arm], e = sk.pos[fore], w = sk.pos[hand];
    const Vec3 d = (e - a).normalized();
    const std::vector<int> chain = {kMxSpine2, sh, arm, fore, hand};
    auto wfn = [&, chain](const Vec3& p) { return chain_weights(sk, chain, p, 0.05); };
    const Vec3 arm_ref = X;
    add_loft(upper,
             {{a + 0.01 * d, 0.052 * L, 0.056 * L},
              {a + 0.07 * d, 0.053 * L, 0.055 * L},
              {a + 0.16 * d, 0.05 * L, 0.05 * L},
              {a + 0.22 * d, 0.048 * L, 0.048 * L}},
             LoftOptions{arm_ref, 12, 2, 2.0, 0.6, 0.0, false}, wfn);
    add_loft(skin,
             {{a + 0.10 * d, 0.043 * L, 0.043 * L},
              {a + 0.20 * d, 0.04 * L, 0.04 * L},
              {e, 0.035 * L, 0.036 * L},
              {e + 0.08 * (w - e), 0.037 * L, 0.04 * L},
              {e + 0.60 * (w - e), 0.03 * L, 0.034 * L},
              {w, 0.024 * L, 0.03 * L}},
             LoftOptions{arm_ref, 12, 2, 2.0, 0.5, 0.5, false}, wfn);
    // Hand: a flat mitten with the palm facing the body, plus a thumb.
    const Vec3 palm_n = Vec3(0, side, 0).cross(d).cross(d).normalized();
    const Vec3 width = d.cross(palm_n).normalized();
    add_ellipsoid(skin, w + 0.07 * d, axes_of(width, palm_n, d), Vec3(0.04 * L, 0.02 * L, 0.08),
                  wfn, 6, 10);
    add_ellipsoid(skin, w + 0.045 * d + 0.03 * width * (left ? 1 : -1) + 0.0 * X,
                  axes_of(width, palm_n, d), Vec3(0.012, 0.012, 0.035), wfn, 4, 6);
  }
  // Legs (trousers to the ankle) and shoes with the toes forward.
  for (int side : {1, -1}) {
    const bool left = side > 0;
    const int up = left ? kMxLeftUpLeg : kMxRightUpLeg;
    const int leg = left ? kMxLeftLeg : kMxRightLeg;
    const int foot = left ? kMxLeftFoot : kMxRightFoot;
    const int toe = left ? kMxLeftToeBase : kMxRightToeBase;
    const std::vector<int> chain = {kMxHips, up, leg, foot};
    auto wfn = [&, chain](const Vec3& p) {
      Weights w = chain_weights(sk, chain, p, 0.07);
      return w.mixed(Weights::one(kMxHips), 0.7 * smoothstep(0.80, 0.97, p.z()));
    };
    const double y0 = side * 0.088, y1 = side * 0.1;
    auto at = [&](double z, double dx) {
      const double t = (0.95 - z) / (0.95 - 0.10);
      return Vec3(dx, y0 + (y1 - y0) * t, z);
    };
    add_loft(lower,
             {{at(0.97, -0.005), 0.085 * L, 0.082 * L},
              {at(0.82, 0.0), 0.08 * L, 0.076 * L},
              {at(0.66, 0.005), 0.067 * L, 0.064 * L},
              {at(0.51, 0.012), 0.056 * L, 0.054 * L},
              {at(0.38, 0.0), 0.058 * L, 0.052 * L},
              {at(0.22, -0.005), 0.046 * L, 0.045 * L},
              {at(0.10, -0.005), 0.047 * L, 0.047 * L}},
             LoftOptions{X, 12, 3, 2.0, 0.4, 0.0, false}, wfn);
    // Shoe: a boxy sweep along the foot, flat sole at z = 0.
    const std::vector<int> fchain = {foot, toe};
    auto fw = [&, fchain](const Vec3& p) { return chain_weights(sk, fchain, p, 0.04); };
    std::vector<LoftKey> keys;
    const double yc = side * 0.102;
    for (const auto& [x, hw, hh] : std::vector<std::array<double, 3>>{{-0.07, 0.036, 0.055},
                                                                      {-0.04, 0.043, 0.062},
                                                                      {0.0, 0.046, 0.058},
                                                                      {0.05, 0.049, 0.045},
                                                                      {0.10, 0.05, 0.036},
                                                                      {0.15, 0.047, 0.027},
                                                                      {0.18, 0.04, 0.021}}) {
      keys.push_back({{x, yc + side * 0.06 * std::max(0.0, x), hh}, hh, hw});
    }
    add_loft(shoes, keys, LoftOptions{Z, 12, 2, 3.0, 0.6, 0.8, false}, fw);
  }
  // Cap with a peak over the forehead.
  {
    auto tmax = [](double phi) {
      return kPi * (0.40 + 0.05 * std::cos(phi));  // a bit lower at the back
    };
    const double t = spec.long_hair ? 0.03 : 0.024;
    add_ellipsoid(hat, hc + Vec3(-0.005, 0, 0.012), axes_of(-X, Y, Z), hr + Vec3(t, t, t - 0.004),
                  head_w, 6, 20, tmax);
    const Mat3 tilt = Eigen::AngleAxisd(0.18, Y).toRotationMatrix();
    add_ellipsoid(hat, hc + Vec3(0.105, 0, 0.058), tilt * axes_of(-X, Y, Z), {0.075, 0.085, 0.007},
                  head_w, 4, 12);
  }
  // Backpack on the back with two shoulder straps.
  {
    auto bw = [&](const Vec3& p) { return chain_weights(sk, spine, p, 0.08); };
    const double back_x = -(bb.chest_d + 0.012);
    add_ellipsoid(bag, {back_x - 0.065, 0, 1.25}, axes_of(-X, Y, Z), {0.075, 0.15, 0.2}, bw, 8, 16,
                  nullptr, 4.0);
    for (int side : {1, -1}) {
      const double y = side * 0.085;
      add_loft(bag,
               {{{back_x - 0.02, y, 1.39}, 0.008, 0.022},
                {{-0.06, y, 1.49}, 0.008, 0.022},
                {{0.04, y, 1.47}, 0.008, 0.022},
                {{bb.chest_d + 0.018, y, 1.38}, 0.008, 0.022},
                {{bb.chest_d + 0.022, y + side * 0.01, 1.22}, 0.008, 0.02}},
               LoftOptions{Y.cross(Vec3(1, 0, 0.3)).cross(Y), 8, 2, 2.0, 0.5, 0.5, false, 2}, bw);
    }
  }
  return Human{sk, {skin, hair, upper, lower, shoes, eyes, hat, bag, trim, sclera, lips}};
}

// ---- glTF writing --------------------------------------------------------------------

// glTF axes from body axes: glTF x = body y (left), y = body z (up), z = body x (forward).
Eigen::Vector3f to_gltf(const Vec3& b) { return Eigen::Vector3f(b.y(), b.z(), b.x()); }

struct Writer {
  tinygltf::Model model;
  std::vector<unsigned char>& data() { return model.buffers[0].data; }

  int add_view(const void* bytes, size_t size, int target) {
    while (data().size() % 4) data().push_back(0);
    const size_t offset = data().size();
    data().resize(offset + size);
    std::memcpy(data().data() + offset, bytes, size);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = offset;
    v.byteLength = size;
    if (target) v.target = target;
    model.bufferViews.push_back(v);
    return static_cast<int>(model.bufferViews.size() - 1);
  }
  int add_accessor(const void* bytes, size_t count, int type, int component, size_t elem_size,
                   int target, bool normalized = false) {
    tinygltf::Accessor a;
    a.bufferView = add_view(bytes, count * elem_size, target);
    a.count = count;
    a.type = type;
    a.componentType = component;
    a.normalized = normalized;
    model.accessors.push_back(a);
    return static_cast<int>(model.accessors.size() - 1);
  }
};

bool write_human(const BaseSpec& spec, double height_m, const std::filesystem::path& dir) {
  Human human = make_human(spec);
  const Skeleton& sk = human.skeleton;
  std::vector<Part>& parts = human.parts;
  const double scale = height_m / 1.75;
  Writer w;
  w.model.asset.version = "2.0";
  w.model.asset.generator = "csrd_make_humans";
  w.model.buffers.resize(1);
  w.model.buffers[0].uri = spec.name + ".bin";

  // Joint nodes: rest rotation identity, translation relative to the parent.
  const auto& names = mixamo_joint_names();
  const auto& parents = mixamo_joint_parents();
  for (int j = 0; j < kNumMixamoJoints; ++j) {
    tinygltf::Node n;
    n.name = std::string(kMixamoPrefix) + std::string(names[j]);
    const Vec3 rel = (sk.pos[j] - (parents[j] >= 0 ? sk.pos[parents[j]] : Vec3::Zero())) * scale;
    const Eigen::Vector3f t = to_gltf(rel);
    n.translation = {t.x(), t.y(), t.z()};
    for (int c = 0; c < kNumMixamoJoints; ++c)
      if (parents[c] == j) n.children.push_back(c);
    w.model.nodes.push_back(n);
  }
  // Inverse bind matrices: the joints' rest frames are pure translations.
  std::vector<float> ibm;
  for (int j = 0; j < kNumMixamoJoints; ++j) {
    const Eigen::Vector3f t = to_gltf(sk.pos[j] * scale);
    const float m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -t.x(), -t.y(), -t.z(), 1};
    ibm.insert(ibm.end(), m, m + 16);
  }
  tinygltf::Skin skin;
  skin.name = "human";
  skin.skeleton = kMxHips;
  for (int j = 0; j < kNumMixamoJoints; ++j) skin.joints.push_back(j);
  skin.inverseBindMatrices = w.add_accessor(ibm.data(), kNumMixamoJoints, TINYGLTF_TYPE_MAT4,
                                            TINYGLTF_COMPONENT_TYPE_FLOAT, 64, 0);
  w.model.skins.push_back(skin);

  tinygltf::Mesh mesh;
  mesh.name = "human";
  for (Part& part : parts) {
    part.compute_normals();
    tinygltf::Material mat;
    mat.name = part.material;
    mat.pbrMetallicRoughness.baseColorFactor = {part.color.x(), part.color.y(), part.color.z(),
                                                1.0};
    mat.pbrMetallicRoughness.metallicFactor = 0.0;
    mat.pbrMetallicRoughness.roughnessFactor = 0.8;
    w.model.materials.push_back(mat);

    std::vector<float> pos, nrm, uv, wts;
    std::vector<uint8_t> jts;
    std::vector<double> lo(3, 1e9), hi(3, -1e9);
    for (size_t v = 0; v < part.pos.size(); ++v) {
      const Eigen::Vector3f p = to_gltf(part.pos[v] * scale);
      const Eigen::Vector3f n = to_gltf(part.nrm[v]);
      for (int k = 0; k < 3; ++k) {
        pos.push_back(p[k]);
        nrm.push_back(n[k]);
        lo[k] = std::min<double>(lo[k], p[k]);
        hi[k] = std::max<double>(hi[k], p[k]);
      }
      uv.push_back(static_cast<float>(part.uv[v].x() * scale));
      uv.push_back(static_cast<float>(part.uv[v].y() * scale));
      for (int k = 0; k < 4; ++k) {
        jts.push_back(part.joints[v][k]);
        wts.push_back(part.weights[v][k]);
      }
    }
    const size_t nv = part.pos.size();
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.material = static_cast<int>(w.model.materials.size() - 1);
    prim.attributes["POSITION"] =
        w.add_accessor(pos.data(), nv, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT, 12,
                       TINYGLTF_TARGET_ARRAY_BUFFER);
    w.model.accessors.back().minValues = lo;
    w.model.accessors.back().maxValues = hi;
    prim.attributes["NORMAL"] =
        w.add_accessor(nrm.data(), nv, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT, 12,
                       TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.attributes["TEXCOORD_0"] =
        w.add_accessor(uv.data(), nv, TINYGLTF_TYPE_VEC2, TINYGLTF_COMPONENT_TYPE_FLOAT, 8,
                       TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.attributes["JOINTS_0"] =
        w.add_accessor(jts.data(), nv, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, 4,
                       TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.attributes["WEIGHTS_0"] =
        w.add_accessor(wts.data(), nv, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_FLOAT, 16,
                       TINYGLTF_TARGET_ARRAY_BUFFER);
    if (nv < 65536) {
      std::vector<uint16_t> idx(part.idx.begin(), part.idx.end());
      prim.indices = w.add_accessor(idx.data(), idx.size(), TINYGLTF_TYPE_SCALAR,
                                    TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, 2,
                                    TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    } else {
      prim.indices = w.add_accessor(part.idx.data(), part.idx.size(), TINYGLTF_TYPE_SCALAR,
                                    TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, 4,
                                    TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    }
    mesh.primitives.push_back(prim);
    std::cout << spec.name << " " << part.material << ": " << nv << " vertices, "
              << part.idx.size() / 3 << " triangles\n";
  }
  w.model.meshes.push_back(mesh);
  tinygltf::Node mesh_node;
  mesh_node.name = "Body";
  mesh_node.mesh = 0;
  mesh_node.skin = 0;
  w.model.nodes.push_back(mesh_node);
  tinygltf::Scene scene;
  scene.name = spec.name;
  scene.nodes = {kMxHips, static_cast<int>(w.model.nodes.size() - 1)};
  w.model.scenes.push_back(scene);
  w.model.defaultScene = 0;

  tinygltf::TinyGLTF gltf;
  const std::filesystem::path out = dir / (spec.name + ".gltf");
  if (!gltf.WriteGltfSceneToFile(&w.model, out.string(), false, false, true, false)) {
    std::cerr << "cannot write " << out << "\n";
    return false;
  }
  std::cout << "wrote " << out << "\n";
  return true;
}

}  // namespace
}  // namespace csrd

int main(int argc, char** argv) {
  const std::filesystem::path dir =
      argc > 1 ? std::filesystem::path(argv[1])
               : std::filesystem::path(CSRD_SOURCE_DIR) / "assets" / "humans";
  std::filesystem::create_directories(dir);
  // Index order is the base_model index of csrd::Appearance.
  const std::vector<std::pair<csrd::BaseSpec, double>> bases = {
      {{"human_slim_short", false, false}, 1.72},
      {{"human_slim_long", false, true}, 1.68},
      {{"human_broad_short", true, false}, 1.80},
      {{"human_broad_long", true, true}, 1.74},
  };
  for (const auto& [spec, height] : bases) {
    if (!csrd::write_human(spec, height, dir)) return 1;
  }
  return 0;
}
