// csrd's own ray-triangle test. Embree's kernels differ by instruction set (SSE, AVX,
// AVX2, AVX-512: other SIMD widths, FMA, approximate reciprocals), so the hits it accepts
// at a triangle's edge and the t, barycentrics and normal it reports differ in their last
// bits from machine to machine. csrd lets Embree find candidate triangles only and
// decides every hit with this test: double precision, plain IEEE arithmetic, the same
// bits on every x86-64 CPU (built with -ffp-contract=off, so no FMA).
#pragma once

#include <Eigen/Core>

#include "core/triangle_mesh.h"

namespace csrd {

struct TriangleHit {
  bool hit = false;
  double t = 0.0;            // distance along the ray (|dir| units)
  float u = 0.0f, v = 0.0f;  // barycentrics of vertices 1 and 2
  Eigen::Vector3f geometric_normal = Eigen::Vector3f::Zero();  // (v1 - v0) x (v2 - v0)
};

// Whether the line org + t dir (any t) meets triangle `prim` of `mesh`, and where.
// Edges and vertices belong to the triangle; a ray in the triangle's plane misses it.
TriangleHit intersect_triangle(const TriangleMesh& mesh, unsigned prim, const Eigen::Vector3f& org,
                               const Eigen::Vector3f& dir);

// Triangle `prim` grown in its plane so that every edge lies `margin_m` further out:
// what Embree is given, so that it offers every triangle intersect_triangle() accepts as
// a candidate whatever its kernels' rounding. Writes 3 vertices (9 floats).
void grown_triangle(const TriangleMesh& mesh, unsigned prim, double margin_m, float* out_xyz9);

}  // namespace csrd
