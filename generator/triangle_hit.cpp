#include "generator/triangle_hit.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace csrd {

TriangleHit intersect_triangle(const TriangleMesh& mesh, unsigned prim, const Eigen::Vector3f& org,
                               const Eigen::Vector3f& dir) {
  CSRD_CHECK(3 * static_cast<size_t>(prim) + 2 < mesh.indices.size(), "primitive out of range");
  using V = Eigen::Vector3d;
  const V p0 = mesh.positions[mesh.indices[3 * prim]].cast<double>();
  const V p1 = mesh.positions[mesh.indices[3 * prim + 1]].cast<double>();
  const V p2 = mesh.positions[mesh.indices[3 * prim + 2]].cast<double>();
  const V o = org.cast<double>(), d = dir.cast<double>();
  // Moeller-Trumbore in double: the inputs are floats, so its rounding lies far below
  // the float results and is the same on every CPU.
  const V e1 = p1 - p0, e2 = p2 - p0;
  const V pvec = d.cross(e2);
  const double det = e1.dot(pvec);
  TriangleHit hit;
  if (!(std::abs(det) > 0.0)) return hit;
  const V tvec = o - p0;
  const double u = tvec.dot(pvec) / det;
  if (!(u >= 0.0 && u <= 1.0)) return hit;
  const V qvec = tvec.cross(e1);
  const double v = d.dot(qvec) / det;
  if (!(v >= 0.0 && u + v <= 1.0)) return hit;
  hit.hit = true;
  hit.t = e2.dot(qvec) / det;
  hit.u = static_cast<float>(u);
  hit.v = static_cast<float>(v);
  hit.geometric_normal = e1.cross(e2).cast<float>();
  return hit;
}

void grown_triangle(const TriangleMesh& mesh, unsigned prim, double margin_m, float* out) {
  using V = Eigen::Vector3d;
  const V p[3] = {mesh.positions[mesh.indices[3 * prim]].cast<double>(),
                  mesh.positions[mesh.indices[3 * prim + 1]].cast<double>(),
                  mesh.positions[mesh.indices[3 * prim + 2]].cast<double>()};
  // Scaling about the incentre by 1 + margin / inradius moves every edge out by margin.
  const double a = (p[1] - p[2]).norm(), b = (p[2] - p[0]).norm(), c = (p[0] - p[1]).norm();
  const double perimeter = a + b + c;
  const double area2 = (p[1] - p[0]).cross(p[2] - p[0]).norm();
  double scale = 1.0;
  V incentre = p[0];
  if (perimeter > 0.0 && area2 > 0.0) {
    incentre = (a * p[0] + b * p[1] + c * p[2]) / perimeter;
    const double inradius = area2 / perimeter;
    scale = 1.0 + std::min(margin_m / inradius, 1e4);  // slivers: bounded growth
  }
  for (int k = 0; k < 3; ++k) {
    const V q = incentre + (p[k] - incentre) * scale;
    out[3 * k] = static_cast<float>(q.x());
    out[3 * k + 1] = static_cast<float>(q.y());
    out[3 * k + 2] = static_cast<float>(q.z());
  }
}

}  // namespace csrd
