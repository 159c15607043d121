// Surface description shared by the scene builders and the renderer. Albedos are
// linear RGB in [0, 1]; a procedural pattern mixes albedo and albedo2 over the UVs.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace csrd {

enum class Pattern : uint8_t {
  kSolid = 0,
  kStripes,  // horizontal stripes over v
  kChecks,   // checks over (u, v)
  kDenim,    // fine diagonal twill noise
  kAsphalt,  // grainy noise
  kPaving,   // square slabs with joints
  kGrass,    // noisy blades
  kBrick,    // bricks with mortar
  kWindows,  // facade: window grid over wall
  kBark,
  kLeaves,
};

struct Material {
  Eigen::Vector3f albedo = Eigen::Vector3f(0.5f, 0.5f, 0.5f);
  Eigen::Vector3f albedo2 = Eigen::Vector3f(0.3f, 0.3f, 0.3f);
  Pattern pattern = Pattern::kSolid;
  float pattern_scale = 1.0f;  // pattern repeats per UV unit (UVs are in meters where possible)

  bool operator==(const Material& o) const {
    return albedo == o.albedo && albedo2 == o.albedo2 && pattern == o.pattern &&
           pattern_scale == o.pattern_scale;
  }
};

}  // namespace csrd
