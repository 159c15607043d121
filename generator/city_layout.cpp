#include "generator/city_layout.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/rng.h"

namespace csrd {

namespace {

Vec2 to_local(const Footprint& f, const Vec2& p) {
  return point_in_ego(Pose2{f.center, f.yaw_deg}, p);
}

double snap(double x, double grid = 0.5) { return std::round(x / grid) * grid; }

}  // namespace

double Footprint::gap_to_disc(const Vec2& p, double radius) const {
  const Vec2 q = to_local(*this, p);
  const Vec2 d(std::max(std::abs(q.x()) - half_extent.x(), 0.0),
               std::max(std::abs(q.y()) - half_extent.y(), 0.0));
  return d.norm() - radius;
}

double Footprint::gap_to(const Footprint& other) const {
  // Distance from the other box's corners/centre to this box, minus nothing: exact enough
  // for rejection sampling of props, where a small conservative margin is added anyway.
  double gap = std::numeric_limits<double>::infinity();
  const double c = std::cos(deg_to_rad(other.yaw_deg)), s = std::sin(deg_to_rad(other.yaw_deg));
  for (int i = 0; i < 5; ++i) {
    Vec2 local = Vec2::Zero();
    if (i < 4)
      local =
          Vec2((i & 1 ? 1 : -1) * other.half_extent.x(), (i & 2 ? 1 : -1) * other.half_extent.y());
    const Vec2 p =
        other.center + Vec2(c * local.x() - s * local.y(), s * local.x() + c * local.y());
    gap = std::min(gap, gap_to_disc(p, 0.0));
  }
  // The other way round catches a small box inside a large one's edge.
  const double c2 = std::cos(deg_to_rad(yaw_deg)), s2 = std::sin(deg_to_rad(yaw_deg));
  for (int i = 0; i < 5; ++i) {
    Vec2 local = Vec2::Zero();
    if (i < 4) local = Vec2((i & 1 ? 1 : -1) * half_extent.x(), (i & 2 ? 1 : -1) * half_extent.y());
    const Vec2 p = center + Vec2(c2 * local.x() - s2 * local.y(), s2 * local.x() + c2 * local.y());
    gap = std::min(gap, other.gap_to_disc(p, 0.0));
  }
  return gap;
}

GroundKind CityLayout::ground_at(const Vec2& p) const {
  GroundKind kind = GroundKind::kPlaza;
  for (const auto& r : ground)
    if (p.x() >= r.min.x() && p.x() < r.max.x() && p.y() >= r.min.y() && p.y() < r.max.y())
      kind = r.kind;
  return kind;
}

double CityLayout::obstacle_gap(const Vec2& p, double radius) const {
  double gap = std::numeric_limits<double>::infinity();
  for (const auto& b : buildings) gap = std::min(gap, b.footprint.gap_to_disc(p, radius));
  for (const auto& prop : props) gap = std::min(gap, prop.footprint.gap_to_disc(p, radius));
  return gap;
}

uint64_t layout_seed(uint64_t dataset_seed, int layout_index) {
  return hash_keys({dataset_seed, kLayoutStream, static_cast<uint64_t>(layout_index)});
}

namespace {

struct Road {
  bool along_x;   // the road runs parallel to world x
  double offset;  // its centre line's coordinate across
  double half_width;
};

Prop make_prop(PropKind kind, const Vec2& at, double yaw_deg, Rng& rng) {
  Prop p;
  p.kind = kind;
  p.footprint.center = at;
  p.footprint.yaw_deg = yaw_deg;
  p.style = rng.uniform_int(0, 7);
  switch (kind) {
    case PropKind::kTree:
      p.footprint.half_extent = Vec2(0.25, 0.25);  // trunk; people may stand under the canopy
      p.height_m = rng.uniform(5.0, 9.0);
      break;
    case PropKind::kLampPost:
      p.footprint.half_extent = Vec2(0.12, 0.12);
      p.height_m = rng.uniform(4.0, 6.0);
      break;
    case PropKind::kBench:
      p.footprint.half_extent = Vec2(0.9, 0.3);
      p.height_m = 0.85;
      break;
    case PropKind::kBin:
      p.footprint.half_extent = Vec2(0.25, 0.25);
      p.height_m = 0.95;
      break;
    case PropKind::kBollard:
      p.footprint.half_extent = Vec2(0.1, 0.1);
      p.height_m = 0.9;
      break;
    case PropKind::kCar:
      p.footprint.half_extent = Vec2(2.2, 0.9);
      p.height_m = rng.uniform(1.4, 1.6);
      break;
    case PropKind::kPlanter:
      p.footprint.half_extent = Vec2(rng.uniform(0.5, 1.2), rng.uniform(0.5, 1.2));
      p.height_m = 0.5;
      break;
  }
  return p;
}

bool fits(const CityLayout& layout, const Prop& p, double margin) {
  for (const auto& b : layout.buildings)
    if (b.footprint.gap_to(p.footprint) < margin) return false;
  for (const auto& q : layout.props) {
    const double need = (p.kind == PropKind::kTree && q.kind == PropKind::kTree) ? 3.0 : margin;
    if (q.footprint.gap_to(p.footprint) < need) return false;
  }
  return true;
}

}  // namespace

CityLayout sample_city_layout(const SceneConfig& config, int layout_index) {
  CityLayout layout;
  layout.index = layout_index;
  layout.seed = layout_seed(config.seed, layout_index);
  layout.area_half_m = Vec2(config.area_x_m / 2, config.area_y_m / 2);
  Rng rng(layout.seed);
  const Vec2 half = layout.area_half_m;
  // Streets beyond the area, then building fronts.
  const double ring = 9.0;
  layout.extent_m = std::max(half.x(), half.y()) + ring + 30.0;
  const double E = layout.extent_m;

  // Ground: plaza paving everywhere, grass patches, then roads with sidewalks.
  layout.ground.push_back({GroundKind::kPlaza, Vec2(-E, -E), Vec2(E, E)});
  const int grass_patches = rng.uniform_int(0, 3);
  for (int i = 0; i < grass_patches; ++i) {
    const Vec2 c(rng.uniform(-half.x(), half.x()), rng.uniform(-half.y(), half.y()));
    const Vec2 h(rng.uniform(1.5, 5.0), rng.uniform(1.5, 5.0));
    layout.ground.push_back({GroundKind::kGrass, Vec2(snap(c.x() - h.x()), snap(c.y() - h.y())),
                             Vec2(snap(c.x() + h.x()), snap(c.y() + h.y()))});
  }
  std::vector<Road> roads;
  // A ring road around the area (in front of the buildings) and 0-2 roads through it.
  for (int side = 0; side < 4; ++side) {
    const bool along_x = side % 2 == 0;
    const double sign = side < 2 ? 1.0 : -1.0;
    const double h = along_x ? half.y() : half.x();
    roads.push_back({along_x, sign * (h + 4.5), 3.5});
  }
  const int through = rng.uniform_int(0, 2);
  const bool first_along_x = rng.bernoulli(0.5);
  for (int i = 0; i < through; ++i) {
    const bool along_x = (i == 0) == first_along_x;
    const double h = along_x ? half.y() : half.x();
    roads.push_back({along_x, snap(rng.uniform(-0.5 * h, 0.5 * h)), 3.5});
  }
  auto road_rect = [&](const Road& r, double extra, GroundKind kind) {
    const double lo = snap(r.offset - r.half_width - extra),
                 hi = snap(r.offset + r.half_width + extra);
    layout.ground.push_back(r.along_x ? GroundRect{kind, Vec2(-E, lo), Vec2(E, hi)}
                                      : GroundRect{kind, Vec2(lo, -E), Vec2(hi, E)});
  };
  for (const auto& r : roads) road_rect(r, 2.5, GroundKind::kSidewalk);
  for (const auto& r : roads) road_rect(r, 0.0, GroundKind::kRoad);
  // Dashed centre lines (drawn on top of the asphalt; crossings stay unmarked).
  for (const auto& r : roads) {
    for (double s = -E; s < E; s += 6.0) {
      const Vec2 along(s, s + 3.0);
      auto crosses = [&](double t) {
        for (const auto& o : roads)
          if (o.along_x != r.along_x && std::abs(t - o.offset) < o.half_width + 1.0) return true;
        return false;
      };
      if (crosses(s) || crosses(s + 3.0)) continue;
      if (r.along_x)
        layout.ground.push_back({GroundKind::kMarking, Vec2(along.x(), r.offset - 0.06),
                                 Vec2(along.y(), r.offset + 0.06)});
      else
        layout.ground.push_back({GroundKind::kMarking, Vec2(r.offset - 0.06, along.x()),
                                 Vec2(r.offset + 0.06, along.y())});
    }
  }

  // Buildings: rows behind the ring roads' outer sidewalks, facing the area.
  for (int side = 0; side < 4; ++side) {
    const bool along_x = side % 2 == 0;
    const double sign = side < 2 ? 1.0 : -1.0;
    const double h_across = along_x ? half.y() : half.x();
    const double front = h_across + ring + rng.uniform(0.0, 1.5);
    double s = -E + rng.uniform(0.0, 4.0);
    while (s < E - 6.0) {
      const double width = rng.uniform(7.0, 18.0);
      const double depth = rng.uniform(10.0, 18.0);
      Building b;
      const double along = s + width / 2, across = sign * (front + depth / 2);
      b.footprint.center = along_x ? Vec2(along, across) : Vec2(across, along);
      b.footprint.half_extent = along_x ? Vec2(width / 2, depth / 2) : Vec2(depth / 2, width / 2);
      b.height_m = rng.uniform(7.0, 28.0);
      b.style = rng.uniform_int(0, 7);
      // Keep cross streets open.
      bool blocked = false;
      for (const auto& r : roads) {
        if (r.along_x == along_x) continue;
        if (std::abs(along - r.offset) < width / 2 + r.half_width + 2.5) blocked = true;
      }
      if (!blocked && (layout.buildings.empty() ||
                       b.footprint.gap_to(layout.buildings.back().footprint) > 0.05))
        layout.buildings.push_back(b);
      s += width + rng.uniform(0.0, 2.5);
    }
  }

  auto on_road = [&](const Vec2& p, double margin) {
    for (const auto& r : roads) {
      const double t = r.along_x ? p.y() : p.x();
      if (std::abs(t - r.offset) < r.half_width + margin) return true;
    }
    return false;
  };
  auto inside_area = [&](const Vec2& p) {
    return std::abs(p.x()) < half.x() && std::abs(p.y()) < half.y();
  };

  auto place = [&](PropKind kind, int count, bool inside, int attempts_per_item) {
    for (int n = 0; n < count; ++n) {
      for (int attempt = 0; attempt < attempts_per_item; ++attempt) {
        Vec2 p;
        if (inside) {
          p = Vec2(rng.uniform(-half.x(), half.x()), rng.uniform(-half.y(), half.y()));
        } else {
          const double r = std::max(half.x(), half.y()) + ring;
          p = Vec2(rng.uniform(-r, r), rng.uniform(-r, r));
          if (inside_area(p)) continue;
        }
        double yaw = 90.0 * rng.uniform_int(0, 3) + rng.uniform(-5, 5);
        if (kind == PropKind::kCar) {
          // Parked at a road's kerb, along the road.
          const Road& road = roads[rng.uniform_int(0, static_cast<int>(roads.size()) - 1)];
          const double kerb = road.offset + (rng.bernoulli(0.5) ? 1 : -1) * (road.half_width - 1.1);
          if (road.along_x)
            p.y() = kerb;
          else
            p.x() = kerb;
          yaw =
              (road.along_x ? 0.0 : 90.0) + (rng.bernoulli(0.5) ? 180.0 : 0.0) + rng.uniform(-3, 3);
          if (inside != inside_area(p)) continue;
        } else if (on_road(p, 0.3)) {
          continue;
        }
        Prop prop = make_prop(kind, p, wrap_deg(yaw), rng);
        if (fits(layout, prop, 0.4)) {
          layout.props.push_back(prop);
          break;
        }
      }
    }
  };

  place(PropKind::kCar, rng.uniform_int(0, config.cars_inside_max), true, 30);
  place(PropKind::kTree, rng.uniform_int(0, config.trees_inside_max), true, 30);
  const int inside_props = rng.uniform_int(0, config.props_inside_max);
  for (int i = 0; i < inside_props; ++i) {
    static const PropKind kinds[] = {PropKind::kBench, PropKind::kBin, PropKind::kLampPost,
                                     PropKind::kBollard, PropKind::kPlanter};
    place(kinds[rng.uniform_int(0, 4)], 1, true, 30);
  }
  for (int i = 0; i < config.props_around; ++i) {
    static const PropKind kinds[] = {PropKind::kTree, PropKind::kTree,   PropKind::kLampPost,
                                     PropKind::kCar,  PropKind::kCar,    PropKind::kBench,
                                     PropKind::kBin,  PropKind::kBollard};
    place(kinds[rng.uniform_int(0, 7)], 1, false, 10);
  }
  return layout;
}

}  // namespace csrd
