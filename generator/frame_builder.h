// Builds one frame: draws it from its own random stream (seed, frame), places and
// poses the people, assembles the Embree scene and annotates every view.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <vector>

#include "assets/appearance.h"
#include "assets/human_model.h"
#include "assets/posed_human.h"
#include "core/annotation.h"
#include "core/rng.h"
#include "generator/annotate.h"
#include "generator/city_layout.h"
#include "generator/embree_scene.h"
#include "generator/scene_config.h"

namespace csrd {

// A person as drawn for a frame, before and after posing.
struct PlacedPerson {
  int id = 0;
  int identity = 0;
  bool is_camera_wearer = false;
  int view = 0;  // the view this person's camera renders, 0 = none
  Vec2 position = Vec2::Zero();
  double yaw_deg = 0.0;
  GaitState gait;
  BodyShape shape;
  PosedHuman posed;  // body frame
  Rigid3 world_from_body = Rigid3::Identity();
};

struct CityEntry {
  CityLayout layout;
  std::shared_ptr<const StaticScene> scene;
};

struct BuiltFrame {
  FrameAnnotation annotation;
  std::vector<PlacedPerson> people;
  std::shared_ptr<const CityEntry> city;
  std::unique_ptr<FrameScene> scene;  // people in world frame, subject ids = person ids
};

class FrameBuilder {
 public:
  // Loads the humanoid assets named by the config (errors name the file).
  explicit FrameBuilder(SceneConfig config);

  const SceneConfig& config() const { return config_; }
  const AppearanceModel& appearance() const { return appearance_; }
  // Pure function of (config, frame, rule); thread-safe. Use kAllInView when the views
  // will be rendered and their id buffers applied.
  BuiltFrame build(int frame, ListingRule rule = ListingRule::kSampledSurface) const;
  std::shared_ptr<const CityEntry> city(int layout_index) const;

  // The people of a frame without scene or annotations (used by build and tests). With
  // static cameras, `rig` (the stream of the frame's layout and split) draws everything about
  // the rendered cameras' wearers, so every frame of the layout repeats them.
  std::vector<PlacedPerson> place_people(int frame, Rng& rng, const CityLayout& layout,
                                         Rng* rig = nullptr) const;

 private:
  SceneConfig config_;
  std::vector<HumanModel> humans_;
  AppearanceModel appearance_;
  mutable std::mutex city_mutex_;
  mutable std::map<int, std::shared_ptr<const CityEntry>> cities_;
};

// The top camera: straight down over the area centre, image x = world +x, image up =
// world +y, high enough to see the area plus the margin.
PinholeCamera top_view_camera(const SceneConfig& config);

}  // namespace csrd
