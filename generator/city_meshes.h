// Triangle meshes of a city layout, in world coordinates.
#pragma once

#include <vector>

#include "core/triangle_mesh.h"
#include "generator/city_layout.h"

namespace csrd {

struct CityMeshes {
  TriangleMesh ground;
  TriangleMesh buildings;
  TriangleMesh props;
};

CityMeshes build_city_meshes(const CityLayout& layout);

// Materials of ground kinds (also used by the renderer's legend and tests).
Material ground_material(GroundKind kind);

}  // namespace csrd
