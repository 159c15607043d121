// Triangle meshes as the generator hands them to Embree and the renderer: float
// positions, optional per-vertex normals and UVs, one material index per triangle
// into the mesh's own material table.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/material.h"

namespace csrd {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> normals;     // empty or one per vertex
  std::vector<Eigen::Vector2f> uvs;         // empty or one per vertex
  std::vector<uint32_t> indices;            // 3 per triangle
  std::vector<uint16_t> triangle_material;  // one per triangle
  std::vector<Material> materials;

  size_t num_triangles() const { return indices.size() / 3; }
  size_t num_vertices() const { return positions.size(); }
  // Appends `other`, remapping its material indices into this mesh's table.
  void append(const TriangleMesh& other);
};

}  // namespace csrd
