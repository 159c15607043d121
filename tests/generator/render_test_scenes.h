// Small scenes for the renderer tests: an analytic wall, box stand-ins for people and
// the default city; cameras from position + yaw/pitch.
#pragma once

#include <memory>
#include <vector>

#include "core/camera.h"
#include "core/json_io.h"
#include "generator/city_layout.h"
#include "generator/city_meshes.h"
#include "generator/embree_scene.h"
#include "generator/mesh_builder.h"
#include "generator/scene_config.h"

namespace csrd::render_test {

inline PinholeCamera make_camera(int w, int h, const Vec3& position, double yaw_deg,
                                 double pitch_deg, double focal_px = 0.0) {
  PinholeCamera cam;
  cam.width = w;
  cam.height = h;
  cam.K = intrinsics_from_sensor(w, h, 5.7, 7.2, 5.4);
  if (focal_px > 0) cam.K(0, 0) = cam.K(1, 1) = focal_px;
  Rigid3 world_from_cam = Rigid3::Identity();
  world_from_cam.linear() = world_from_cam_rotation(yaw_deg, pitch_deg, 0.0);
  world_from_cam.translation() = position;
  cam.cam_from_world = world_from_cam.inverse();
  return cam;
}

// A wall facing -x at x = distance, spanning y, z in [-half, half] (+ z offset).
inline TriangleMesh wall_mesh(double distance, double half, double z_lo = -1e9, double z_hi = 1e9) {
  TriangleMesh mesh;
  MeshBuilder b(mesh);
  Material m;
  m.albedo = Eigen::Vector3f(0.5f, 0.5f, 0.5f);
  const uint16_t mat = b.material(m);
  const double z0 = std::max(-half, z_lo), z1 = std::min(half, z_hi);
  b.quad(Vec3(distance, half, z0), Vec3(distance, -half, z0), Vec3(distance, -half, z1),
         Vec3(distance, half, z1), mat, {0, 0}, {float(2 * half), float(z1 - z0)});
  return mesh;
}

// A box person stand-in: axis-aligned footprint half extents, from z0 to z1.
inline TriangleMesh box_mesh(const Vec2& center, const Vec2& half, double z0, double z1) {
  TriangleMesh mesh;
  MeshBuilder b(mesh);
  Material m;
  m.albedo = Eigen::Vector3f(0.6f, 0.2f, 0.2f);
  m.albedo2 = Eigen::Vector3f(0.1f, 0.1f, 0.4f);
  m.pattern = Pattern::kStripes;
  m.pattern_scale = 5.0f;
  const uint16_t mat = b.material(m);
  b.box(center, half, 0.0, z0, z1, mat, mat, true);
  return mesh;
}

// A person-like stand-in (legs, torso, head) of height h at `at`, facing yaw.
inline TriangleMesh standin_person(const Vec2& at, double yaw_deg, double h, int look) {
  TriangleMesh mesh;
  MeshBuilder b(mesh);
  auto colour = [](float r, float g, float bl) {
    Material m;
    m.albedo = Eigen::Vector3f(r, g, bl);
    return m;
  };
  Material shirt =
      colour(0.5f - 0.1f * (look % 4), 0.15f + 0.1f * (look % 3), 0.1f + 0.15f * (look % 5));
  shirt.albedo2 = Eigen::Vector3f(0.8f, 0.8f, 0.75f);
  shirt.pattern = look % 2 ? Pattern::kStripes : Pattern::kChecks;
  shirt.pattern_scale = 8.0f;
  Material jeans = colour(0.08f, 0.12f, 0.25f);
  jeans.albedo2 = Eigen::Vector3f(0.15f, 0.2f, 0.35f);
  jeans.pattern = Pattern::kDenim;
  jeans.pattern_scale = 60.0f;
  const uint16_t skin = b.material(colour(0.55f, 0.38f, 0.28f));
  const uint16_t top = b.material(shirt);
  const uint16_t legs = b.material(jeans);
  const uint16_t hair = b.material(colour(0.05f, 0.035f, 0.02f));
  const Vec2 side = Vec2(-std::sin(deg_to_rad(yaw_deg)), std::cos(deg_to_rad(yaw_deg)));
  for (double s : {-1.0, 1.0})
    b.ellipsoid(Vec3(at.x() + s * 0.1 * side.x(), at.y() + s * 0.1 * side.y(), 0.25 * h),
                Vec3(0.08, 0.08, 0.25 * h), 12, legs);
  b.ellipsoid(Vec3(at.x(), at.y(), 0.64 * h), Vec3(0.22, 0.22, 0.17 * h), 16, top);
  for (double s : {-1.0, 1.0})
    b.ellipsoid(Vec3(at.x() + s * 0.25 * side.x(), at.y() + s * 0.25 * side.y(), 0.6 * h),
                Vec3(0.05, 0.05, 0.16 * h), 10, top);
  b.ellipsoid(Vec3(at.x(), at.y(), 0.89 * h), Vec3(0.09, 0.09, 0.11 * h), 14, skin);
  b.ellipsoid(Vec3(at.x(), at.y(), 0.93 * h), Vec3(0.095, 0.095, 0.08 * h), 14, hair);
  return mesh;
}

inline std::shared_ptr<const StaticScene> city_scene(int layout_index = 0) {
  const SceneConfig config = config_from_json(Json::object(), "test");
  const CityLayout layout = sample_city_layout(config, layout_index);
  CityMeshes m = build_city_meshes(layout);
  std::vector<TriangleMesh> meshes;
  meshes.push_back(std::move(m.ground));
  meshes.push_back(std::move(m.buildings));
  meshes.push_back(std::move(m.props));
  return std::make_shared<const StaticScene>(std::move(meshes));
}

// Box around the projection of a mesh's vertices (the body's full box).
inline Box projected_box(const PinholeCamera& cam, const TriangleMesh& mesh) {
  Box b{1e30, 1e30, -1e30, -1e30};
  for (const auto& p : mesh.positions) {
    const Vec3 uvz = cam.project(p.cast<double>());
    b[0] = std::min(b[0], uvz.x()), b[1] = std::min(b[1], uvz.y());
    b[2] = std::max(b[2], uvz.x()), b[3] = std::max(b[3], uvz.y());
  }
  return b;
}

}  // namespace csrd::render_test
