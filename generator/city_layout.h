// The static city a frame stands in: ground regions, buildings and props around and
// inside the registration area. A layout is a pure function of (config, seed, index),
// shared by every frame that stands in it.
#pragma once

#include <vector>

#include "core/geometry.h"
#include "generator/scene_config.h"

namespace csrd {

enum class GroundKind { kPlaza, kGrass, kSidewalk, kRoad, kMarking };

// Axis-aligned ground region; later regions cover earlier ones.
struct GroundRect {
  GroundKind kind;
  Vec2 min, max;
};

enum class PropKind { kTree, kLampPost, kBench, kBin, kBollard, kCar, kPlanter };

// Oriented footprint on the ground: centre, half extents along its own axes, heading.
struct Footprint {
  Vec2 center = Vec2::Zero();
  Vec2 half_extent = Vec2::Zero();
  double yaw_deg = 0.0;
  // Gap between this footprint and a disc (negative = they overlap).
  double gap_to_disc(const Vec2& p, double radius) const;
  double gap_to(const Footprint& other) const;  // conservative (bounding discs / corners)
};

struct Building {
  Footprint footprint;
  double height_m = 10.0;
  int style = 0;  // facade palette index
};

struct Prop {
  PropKind kind;
  Footprint footprint;  // what a person may not step into
  double height_m = 1.0;
  int style = 0;  // colour / shape variant
};

struct CityLayout {
  int index = 0;
  uint64_t seed = 0;
  Vec2 area_half_m = Vec2(12.5, 12.5);
  std::vector<GroundRect> ground;
  std::vector<Building> buildings;
  std::vector<Prop> props;
  double extent_m = 60.0;  // ground covers [-extent, extent]^2

  GroundKind ground_at(const Vec2& p) const;
  // Smallest gap between a disc and any building or prop (+inf when there are none).
  double obstacle_gap(const Vec2& p, double radius) const;
};

uint64_t layout_seed(uint64_t dataset_seed, int layout_index);
CityLayout sample_city_layout(const SceneConfig& config, int layout_index);

}  // namespace csrd
