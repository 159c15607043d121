#include "generator/city_meshes.h"

#include <cmath>

#include "core/rng.h"
#include "generator/mesh_builder.h"

namespace csrd {

namespace {

Material mat(float r, float g, float b, float r2, float g2, float b2, Pattern p, float scale) {
  Material m;
  m.albedo = Eigen::Vector3f(r, g, b);
  m.albedo2 = Eigen::Vector3f(r2, g2, b2);
  m.pattern = p;
  m.pattern_scale = scale;
  return m;
}

Material facade_material(int style) {
  // Plaster, brick, concrete, stone tones; albedo2 is the window glass.
  static const Material styles[] = {
      mat(0.55f, 0.48f, 0.38f, 0.05f, 0.07f, 0.09f, Pattern::kWindows, 1.0f),
      mat(0.35f, 0.12f, 0.08f, 0.06f, 0.07f, 0.09f, Pattern::kBrick, 1.0f),
      mat(0.42f, 0.42f, 0.42f, 0.04f, 0.06f, 0.08f, Pattern::kWindows, 1.0f),
      mat(0.60f, 0.58f, 0.52f, 0.05f, 0.06f, 0.08f, Pattern::kWindows, 1.0f),
      mat(0.30f, 0.22f, 0.16f, 0.05f, 0.06f, 0.08f, Pattern::kWindows, 1.0f),
      mat(0.50f, 0.30f, 0.20f, 0.05f, 0.07f, 0.09f, Pattern::kBrick, 1.0f),
      mat(0.25f, 0.28f, 0.30f, 0.03f, 0.05f, 0.07f, Pattern::kWindows, 1.0f),
      mat(0.65f, 0.62f, 0.55f, 0.05f, 0.06f, 0.08f, Pattern::kWindows, 1.0f),
  };
  return styles[style & 7];
}

Material car_paint(int style) {
  static const Eigen::Vector3f colours[] = {
      {0.80f, 0.80f, 0.80f}, {0.03f, 0.03f, 0.03f}, {0.45f, 0.46f, 0.48f}, {0.45f, 0.03f, 0.02f},
      {0.04f, 0.10f, 0.35f}, {0.20f, 0.20f, 0.22f}, {0.70f, 0.70f, 0.72f}, {0.10f, 0.25f, 0.12f}};
  Material m;
  m.albedo = colours[style & 7];
  return m;
}

}  // namespace

Material ground_material(GroundKind kind) {
  switch (kind) {
    case GroundKind::kRoad:
      return mat(0.07f, 0.07f, 0.075f, 0.11f, 0.11f, 0.11f, Pattern::kAsphalt, 4.0f);
    case GroundKind::kSidewalk:
      return mat(0.42f, 0.40f, 0.37f, 0.30f, 0.29f, 0.27f, Pattern::kPaving, 2.0f);
    case GroundKind::kGrass:
      return mat(0.10f, 0.22f, 0.05f, 0.06f, 0.14f, 0.03f, Pattern::kGrass, 6.0f);
    case GroundKind::kMarking:
      return mat(0.75f, 0.75f, 0.72f, 0.65f, 0.65f, 0.62f, Pattern::kSolid, 1.0f);
    case GroundKind::kPlaza:
    default:
      return mat(0.50f, 0.46f, 0.40f, 0.38f, 0.35f, 0.31f, Pattern::kPaving, 1.0f);
  }
}

CityMeshes build_city_meshes(const CityLayout& layout) {
  CityMeshes out;
  {
    // Ground: a 0.5 m grid, each row merged into runs of one kind; markings lie 5 mm
    // above the asphalt so they never z-fight.
    MeshBuilder g(out.ground);
    const double cell = 0.5, E = layout.extent_m;
    const int n = static_cast<int>(std::round(2 * E / cell));
    for (int iy = 0; iy < n; ++iy) {
      const double y0 = -E + iy * cell, y1 = y0 + cell;
      int run_start = 0;
      GroundKind run_kind = layout.ground_at(Vec2(-E + 0.5 * cell, y0 + 0.5 * cell));
      auto kind_of = [&](int ix) {
        const GroundKind k = layout.ground_at(Vec2(-E + (ix + 0.5) * cell, y0 + 0.5 * cell));
        return k == GroundKind::kMarking ? GroundKind::kRoad : k;
      };
      run_kind = kind_of(0);
      for (int ix = 1; ix <= n; ++ix) {
        const GroundKind k = ix < n ? kind_of(ix) : run_kind;
        if (ix < n && k == run_kind) continue;
        const double x0 = -E + run_start * cell, x1 = -E + ix * cell;
        const uint16_t m = g.material(ground_material(run_kind));
        g.quad(Vec3(x0, y0, 0), Vec3(x1, y0, 0), Vec3(x1, y1, 0), Vec3(x0, y1, 0), m,
               {float(x0), float(y0)}, {float(x1), float(y1)});
        run_start = ix;
        run_kind = k;
      }
    }
    const uint16_t marking = g.material(ground_material(GroundKind::kMarking));
    for (const auto& r : layout.ground) {
      if (r.kind != GroundKind::kMarking) continue;
      g.quad(Vec3(r.min.x(), r.min.y(), 0.005), Vec3(r.max.x(), r.min.y(), 0.005),
             Vec3(r.max.x(), r.max.y(), 0.005), Vec3(r.min.x(), r.max.y(), 0.005), marking,
             {float(r.min.x()), float(r.min.y())}, {float(r.max.x()), float(r.max.y())});
    }
  }
  {
    MeshBuilder b(out.buildings);
    const uint16_t roof =
        b.material(mat(0.18f, 0.17f, 0.16f, 0.12f, 0.12f, 0.12f, Pattern::kAsphalt, 2.0f));
    for (const auto& bld : layout.buildings) {
      const uint16_t facade = b.material(facade_material(bld.style));
      b.box(bld.footprint.center, bld.footprint.half_extent, bld.footprint.yaw_deg, 0.0,
            bld.height_m, facade, roof);
    }
  }
  {
    MeshBuilder p(out.props);
    const uint16_t bark =
        p.material(mat(0.16f, 0.10f, 0.06f, 0.10f, 0.06f, 0.04f, Pattern::kBark, 8.0f));
    const uint16_t metal =
        p.material(mat(0.06f, 0.07f, 0.07f, 0.06f, 0.07f, 0.07f, Pattern::kSolid, 1.0f));
    const uint16_t wood =
        p.material(mat(0.30f, 0.18f, 0.09f, 0.22f, 0.13f, 0.06f, Pattern::kStripes, 8.0f));
    const uint16_t concrete =
        p.material(mat(0.45f, 0.44f, 0.42f, 0.38f, 0.37f, 0.35f, Pattern::kAsphalt, 6.0f));
    const uint16_t glass =
        p.material(mat(0.03f, 0.04f, 0.05f, 0.03f, 0.04f, 0.05f, Pattern::kSolid, 1.0f));
    const uint16_t tyre =
        p.material(mat(0.02f, 0.02f, 0.02f, 0.02f, 0.02f, 0.02f, Pattern::kSolid, 1.0f));
    const uint16_t lamp =
        p.material(mat(0.85f, 0.85f, 0.80f, 0.85f, 0.85f, 0.80f, Pattern::kSolid, 1.0f));
    const uint16_t soil =
        p.material(mat(0.12f, 0.08f, 0.05f, 0.09f, 0.06f, 0.04f, Pattern::kGrass, 6.0f));
    for (const auto& prop : layout.props) {
      const Footprint& f = prop.footprint;
      const double c = std::cos(deg_to_rad(f.yaw_deg)), s = std::sin(deg_to_rad(f.yaw_deg));
      auto at = [&](double lx, double ly) {
        return Vec2(f.center.x() + c * lx - s * ly, f.center.y() + s * lx + c * ly);
      };
      switch (prop.kind) {
        case PropKind::kTree: {
          Rng rng(hash_keys({layout.seed, static_cast<uint64_t>(&prop - layout.props.data())}));
          const double trunk_h = 0.45 * prop.height_m;
          p.cylinder(f.center, 0.16, 0.0, trunk_h + 0.5, 10, bark);
          const float shade = static_cast<float>(rng.uniform(0.7, 1.2));
          const uint16_t leaves =
              p.material(mat(0.06f * shade, 0.16f * shade, 0.04f * shade, 0.03f * shade,
                             0.09f * shade, 0.02f * shade, Pattern::kLeaves, 3.0f));
          const double crown = 0.5 * (prop.height_m - trunk_h);
          for (int k = 0; k < 3; ++k) {
            const Vec3 off(rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), rng.uniform(-0.3, 0.5));
            const double r = crown * rng.uniform(0.75, 1.0);
            p.ellipsoid(Vec3(f.center.x(), f.center.y(), trunk_h + crown) + off,
                        Vec3(r * 1.1, r * 1.1, r), 14, leaves);
          }
          break;
        }
        case PropKind::kLampPost:
          p.cylinder(f.center, 0.07, 0.0, prop.height_m, 8, metal);
          p.box(at(0.35, 0), Vec2(0.4, 0.12), f.yaw_deg, prop.height_m - 0.1, prop.height_m + 0.05,
                metal, metal, true);
          p.box(at(0.55, 0), Vec2(0.15, 0.09), f.yaw_deg, prop.height_m - 0.16, prop.height_m - 0.1,
                lamp, lamp, true);
          break;
        case PropKind::kBench:
          for (double lx : {-0.75, 0.75})
            p.box(at(lx, 0), Vec2(0.05, 0.25), f.yaw_deg, 0.0, 0.43, metal, metal);
          p.box(f.center, Vec2(0.9, 0.25), f.yaw_deg, 0.43, 0.48, wood, wood, true);
          p.box(at(0, -0.24), Vec2(0.9, 0.03), f.yaw_deg, 0.48, 0.85, wood, wood, true);
          break;
        case PropKind::kBin:
          p.cylinder(f.center, 0.25, 0.0, prop.height_m, 12, prop.style % 2 ? metal : concrete);
          break;
        case PropKind::kBollard:
          p.cylinder(f.center, 0.1, 0.0, prop.height_m, 10, metal);
          break;
        case PropKind::kPlanter:
          p.box(f.center, f.half_extent, f.yaw_deg, 0.0, prop.height_m, concrete, soil);
          break;
        case PropKind::kCar: {
          const uint16_t paint = p.material(car_paint(prop.style));
          const double h = prop.height_m;
          p.box(f.center, Vec2(2.2, 0.88), f.yaw_deg, 0.3, 0.55 * h + 0.2, paint, paint, true);
          p.box(at(-0.2, 0), Vec2(1.2, 0.78), f.yaw_deg, 0.55 * h + 0.2, h, glass, paint);
          for (double lx : {-1.4, 1.4})
            for (double ly : {-0.8, 0.8}) {
              // Wheels as short vertical cylinders: seen from the side they read as tyres.
              p.box(at(lx, ly), Vec2(0.33, 0.1), f.yaw_deg, 0.0, 0.62, tyre, tyre);
            }
          break;
        }
      }
    }
  }
  return out;
}

}  // namespace csrd
