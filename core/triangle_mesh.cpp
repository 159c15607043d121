#include "core/triangle_mesh.h"

#include <algorithm>

#include "core/error.h"

namespace csrd {

void TriangleMesh::append(const TriangleMesh& other) {
  if (positions.empty()) {
    const auto own_materials = std::move(materials);
    *this = other;
    materials = own_materials;
    triangle_material.clear();
  } else {
    CSRD_CHECK(normals.empty() == other.normals.empty() && uvs.empty() == other.uvs.empty(),
               "appending meshes with different vertex attributes");
    const uint32_t base = static_cast<uint32_t>(positions.size());
    positions.insert(positions.end(), other.positions.begin(), other.positions.end());
    normals.insert(normals.end(), other.normals.begin(), other.normals.end());
    uvs.insert(uvs.end(), other.uvs.begin(), other.uvs.end());
    for (uint32_t i : other.indices) indices.push_back(base + i);
  }
  std::vector<uint16_t> remap(other.materials.size());
  for (size_t m = 0; m < other.materials.size(); ++m) {
    auto it = std::find(materials.begin(), materials.end(), other.materials[m]);
    if (it == materials.end()) it = materials.insert(materials.end(), other.materials[m]);
    remap[m] = static_cast<uint16_t>(it - materials.begin());
  }
  for (uint16_t m : other.triangle_material) triangle_material.push_back(remap.at(m));
}

}  // namespace csrd
