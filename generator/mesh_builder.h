// Primitive shapes appended to a TriangleMesh, with outward normals and UVs in meters
// (so procedural patterns keep their physical scale).
#pragma once

#include "core/geometry.h"
#include "core/triangle_mesh.h"

namespace csrd {

class MeshBuilder {
 public:
  explicit MeshBuilder(TriangleMesh& mesh) : mesh_(mesh) {}

  uint16_t material(const Material& m);
  // Quad a-b-c-d counter-clockwise seen from the side the normal points to.
  void quad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, uint16_t material,
            const Eigen::Vector2f& uv_a, const Eigen::Vector2f& uv_c);
  // Box over an oriented footprint from z0 to z1; sides get u along the side, v = height.
  void box(const Vec2& center, const Vec2& half_extent, double yaw_deg, double z0, double z1,
           uint16_t side_material, uint16_t top_material, bool with_bottom = false);
  void cylinder(const Vec2& center, double radius, double z0, double z1, int segments,
                uint16_t material, bool caps = true);
  void ellipsoid(const Vec3& center, const Vec3& radii, int segments, uint16_t material);

 private:
  uint32_t vertex(const Vec3& p, const Vec3& n, const Eigen::Vector2f& uv);
  TriangleMesh& mesh_;
};

}  // namespace csrd
