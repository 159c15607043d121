#include "generator/mesh_builder.h"

#include <algorithm>
#include <cmath>

namespace csrd {

uint16_t MeshBuilder::material(const Material& m) {
  auto it = std::find(mesh_.materials.begin(), mesh_.materials.end(), m);
  if (it != mesh_.materials.end()) return static_cast<uint16_t>(it - mesh_.materials.begin());
  mesh_.materials.push_back(m);
  return static_cast<uint16_t>(mesh_.materials.size() - 1);
}

uint32_t MeshBuilder::vertex(const Vec3& p, const Vec3& n, const Eigen::Vector2f& uv) {
  mesh_.positions.push_back(p.cast<float>());
  mesh_.normals.push_back(n.normalized().cast<float>());
  mesh_.uvs.push_back(uv);
  return static_cast<uint32_t>(mesh_.positions.size() - 1);
}

void MeshBuilder::quad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, uint16_t m,
                       const Eigen::Vector2f& uv_a, const Eigen::Vector2f& uv_c) {
  const Vec3 n = (b - a).cross(c - a).normalized();
  const uint32_t ia = vertex(a, n, uv_a), ib = vertex(b, n, {uv_c.x(), uv_a.y()}),
                 ic = vertex(c, n, uv_c), id = vertex(d, n, {uv_a.x(), uv_c.y()});
  mesh_.indices.insert(mesh_.indices.end(), {ia, ib, ic, ia, ic, id});
  mesh_.triangle_material.insert(mesh_.triangle_material.end(), {m, m});
}

void MeshBuilder::box(const Vec2& center, const Vec2& he, double yaw_deg, double z0, double z1,
                      uint16_t side, uint16_t top, bool with_bottom) {
  const double c = std::cos(deg_to_rad(yaw_deg)), s = std::sin(deg_to_rad(yaw_deg));
  auto corner = [&](double lx, double ly, double z) {
    return Vec3(center.x() + c * lx - s * ly, center.y() + s * lx + c * ly, z);
  };
  const Vec2 local[4] = {
      {-he.x(), -he.y()}, {he.x(), -he.y()}, {he.x(), he.y()}, {-he.x(), he.y()}};
  float u = 0.0f;
  for (int i = 0; i < 4; ++i) {
    const Vec2 p = local[i], q = local[(i + 1) % 4];
    const float len = static_cast<float>((q - p).norm());
    quad(corner(p.x(), p.y(), z0), corner(q.x(), q.y(), z0), corner(q.x(), q.y(), z1),
         corner(p.x(), p.y(), z1), side, {u, static_cast<float>(z0)},
         {u + len, static_cast<float>(z1)});
    u += len;
  }
  quad(corner(-he.x(), -he.y(), z1), corner(he.x(), -he.y(), z1), corner(he.x(), he.y(), z1),
       corner(-he.x(), he.y(), z1), top, {0, 0}, {float(2 * he.x()), float(2 * he.y())});
  if (with_bottom)
    quad(corner(-he.x(), he.y(), z0), corner(he.x(), he.y(), z0), corner(he.x(), -he.y(), z0),
         corner(-he.x(), -he.y(), z0), top, {0, 0}, {float(2 * he.x()), float(2 * he.y())});
}

void MeshBuilder::cylinder(const Vec2& center, double r, double z0, double z1, int segments,
                           uint16_t m, bool caps) {
  const uint32_t base = static_cast<uint32_t>(mesh_.positions.size());
  for (int i = 0; i <= segments; ++i) {
    const double a = 2 * kPi * i / segments;
    const Vec3 n(std::cos(a), std::sin(a), 0);
    const float u = static_cast<float>(a * r);
    vertex(Vec3(center.x() + r * n.x(), center.y() + r * n.y(), z0), n, {u, float(z0)});
    vertex(Vec3(center.x() + r * n.x(), center.y() + r * n.y(), z1), n, {u, float(z1)});
  }
  for (int i = 0; i < segments; ++i) {
    const uint32_t a = base + 2 * i, b = a + 2;
    mesh_.indices.insert(mesh_.indices.end(), {a, b, b + 1, a, b + 1, a + 1});
    mesh_.triangle_material.insert(mesh_.triangle_material.end(), {m, m});
  }
  if (!caps) return;
  const uint32_t centre = vertex(Vec3(center.x(), center.y(), z1), Vec3::UnitZ(), {0, 0});
  for (int i = 0; i < segments; ++i) {
    const double a0 = 2 * kPi * i / segments, a1 = 2 * kPi * (i + 1) / segments;
    const uint32_t p0 =
        vertex(Vec3(center.x() + r * std::cos(a0), center.y() + r * std::sin(a0), z1),
               Vec3::UnitZ(), {float(r * std::cos(a0)), float(r * std::sin(a0))});
    const uint32_t p1 =
        vertex(Vec3(center.x() + r * std::cos(a1), center.y() + r * std::sin(a1), z1),
               Vec3::UnitZ(), {float(r * std::cos(a1)), float(r * std::sin(a1))});
    mesh_.indices.insert(mesh_.indices.end(), {centre, p0, p1});
    mesh_.triangle_material.push_back(m);
  }
}

void MeshBuilder::ellipsoid(const Vec3& c, const Vec3& radii, int segments, uint16_t m) {
  const int rings = std::max(3, segments / 2);
  const uint32_t base = static_cast<uint32_t>(mesh_.positions.size());
  for (int i = 0; i <= rings; ++i) {
    const double theta = kPi * i / rings;  // from the top
    for (int j = 0; j <= segments; ++j) {
      const double phi = 2 * kPi * j / segments;
      const Vec3 unit(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                      std::cos(theta));
      const Vec3 p = c + unit.cwiseProduct(radii);
      const Vec3 n = unit.cwiseQuotient(radii);
      vertex(p, n, {float(phi * radii.x()), float(theta * radii.z())});
    }
  }
  const uint32_t row = segments + 1;
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const uint32_t a = base + i * row + j, b = a + row;
      mesh_.indices.insert(mesh_.indices.end(), {a, b, b + 1, a, b + 1, a + 1});
      mesh_.triangle_material.insert(mesh_.triangle_material.end(), {m, m});
    }
}

}  // namespace csrd
