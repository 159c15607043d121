#include "generator/scene_config.h"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <map>

#include "core/error.h"

namespace csrd {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::filesystem::path write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("csrd_config_test_" + name);
  std::ofstream(path) << text;
  return path;
}

TEST(SceneConfig, PresetsResolveWithTheirDocumentedScale) {
  ConfigRequest r;
  r.preset = "csrd2";
  const SceneConfig c2 = resolve_config(r);
  EXPECT_EQ(c2.views, 2);
  EXPECT_EQ(c2.train_frames, 1000);
  EXPECT_EQ(c2.test_frames, 1000);
  EXPECT_EQ(c2.width, 1024);
  EXPECT_EQ(c2.height, 768);
  EXPECT_EQ(c2.walkers_min, 5);
  EXPECT_EQ(c2.walkers_max, 20);
  EXPECT_EQ(c2.camera_wearers, 5);
  EXPECT_EQ(c2.train_identities(), 633);  // of 1,266: Market-1501's half and half
  r.preset = "csrd5";
  const SceneConfig c5 = resolve_config(r);
  EXPECT_EQ(c5.views, 5);
  EXPECT_EQ(c5.train_frames, 0);
  EXPECT_EQ(c5.test_frames, 1000);
  // CSRD-V's crowd: 10-20 walkers + 5 wearers, so about 16 of the others in every view.
  EXPECT_EQ(c5.walkers_min, 10);
  EXPECT_EQ(c5.walkers_max, 20);
  EXPECT_GT(c5.train_identities(), 0);
  r.preset = "csrd5-sparse";  // the csrd 0.2 crowd, kept for comparison
  const SceneConfig sparse = resolve_config(r);
  EXPECT_EQ(sparse.walkers_min, 5);
  EXPECT_EQ(sparse.crowd_radius_m, 5);
}

TEST(SceneConfig, SetOverridesAndFramesKeepSplitProportions) {
  ConfigRequest r;
  r.preset = "csrd2";
  r.set = {"people.walkers_max=12", "image.format=png"};
  r.frames = 20;
  const SceneConfig c = resolve_config(r);
  EXPECT_EQ(c.walkers_max, 12);
  EXPECT_EQ(c.image_format, "png");
  EXPECT_EQ(c.train_frames, 10);
  EXPECT_EQ(c.test_frames, 10);
  EXPECT_EQ(c.split_of(9), "train");
  EXPECT_EQ(c.split_of(10), "test");
}

TEST(SceneConfig, EveryFieldReachesItsTypedMember) {
  // Every field set away from its default, each to a value of its own: a field bound to
  // the wrong member (or to none) leaves a member at another value.
  const Json j = Json::parse(R"({
    "name": "n1", "description": "d2", "seed": 7, "views": 3,
    "splits": {"train": 11, "test": 13},
    "image": {"width": 320, "height": 240, "focal_mm": 6.1, "sensor_width_mm": 7.7,
              "sensor_height_mm": 5.1, "format": "png", "jpeg_quality": 81,
              "samples_per_pixel": 2},
    "area": {"size_x_m": 31, "size_y_m": 29},
    "people": {"walkers_min": 4, "walkers_max": 9, "camera_wearers": 6, "min_distance_m": 0.8,
               "prop_clearance_m": 0.3, "walking_share": 0.55, "crowd_radius_m": 6.5,
               "height_min_m": 1.55, "height_max_m": 1.9},
    "camera": {"head_turn_deg_max": 14, "pitch_deg_min": -5, "pitch_deg_max": 3,
               "roll_deg_max": 1.5, "band": 0.3, "aim_spread_deg": 19, "arc_deg": 190,
               "static": true},
    "appearance": {"identities": 1000, "lookalike_share": 0.12, "train_identity_share": 0.4,
                   "humans": ["a.gltf", "b.gltf"]},
    "city": {"layouts": 5, "trees_inside_max": 2, "props_inside_max": 4,
             "cars_inside_max": 1, "props_around": 33},
    "environment": {"sun_elevation_deg_min": 26, "sun_elevation_deg_max": 69,
                    "sun_azimuth_deg_min": -170, "sun_azimuth_deg_max": 160},
    "top_view": {"margin_m": 2.5}
  })");
  // The document covers the whole schema (but "preset", which resolving consumes).
  size_t fields = 0;
  for (const auto& f : config_schema()) {
    if (f.path == "/preset") {
      EXPECT_FALSE(f.assign);
      continue;
    }
    EXPECT_TRUE(f.assign) << f.path;
    ASSERT_TRUE(j.contains(Json::json_pointer(f.path))) << f.path;
    EXPECT_NE(j.at(Json::json_pointer(f.path)), f.default_value) << f.path;
    ++fields;
  }
  EXPECT_EQ(fields, config_schema().size() - 1);

  // Written apart from the schema: the member each path must land in.
#define MEMBER(m) [](const SceneConfig& c) { return Json(c.m); }
  const std::map<std::string, std::function<Json(const SceneConfig&)>> member_of = {
      {"/name", MEMBER(name)},
      {"/description", MEMBER(description)},
      {"/seed", MEMBER(seed)},
      {"/views", MEMBER(views)},
      {"/splits/train", MEMBER(train_frames)},
      {"/splits/test", MEMBER(test_frames)},
      {"/image/width", MEMBER(width)},
      {"/image/height", MEMBER(height)},
      {"/image/focal_mm", MEMBER(focal_mm)},
      {"/image/sensor_width_mm", MEMBER(sensor_width_mm)},
      {"/image/sensor_height_mm", MEMBER(sensor_height_mm)},
      {"/image/format", MEMBER(image_format)},
      {"/image/jpeg_quality", MEMBER(jpeg_quality)},
      {"/image/samples_per_pixel", MEMBER(samples_per_pixel)},
      {"/area/size_x_m", MEMBER(area_x_m)},
      {"/area/size_y_m", MEMBER(area_y_m)},
      {"/people/walkers_min", MEMBER(walkers_min)},
      {"/people/walkers_max", MEMBER(walkers_max)},
      {"/people/camera_wearers", MEMBER(camera_wearers)},
      {"/people/min_distance_m", MEMBER(min_distance_m)},
      {"/people/prop_clearance_m", MEMBER(prop_clearance_m)},
      {"/people/walking_share", MEMBER(walking_share)},
      {"/people/crowd_radius_m", MEMBER(crowd_radius_m)},
      {"/people/height_min_m", MEMBER(height_min_m)},
      {"/people/height_max_m", MEMBER(height_max_m)},
      {"/camera/head_turn_deg_max", MEMBER(head_turn_deg_max)},
      {"/camera/pitch_deg_min", MEMBER(pitch_deg_min)},
      {"/camera/pitch_deg_max", MEMBER(pitch_deg_max)},
      {"/camera/roll_deg_max", MEMBER(roll_deg_max)},
      {"/camera/band", MEMBER(camera_band)},
      {"/camera/aim_spread_deg", MEMBER(aim_spread_deg)},
      {"/camera/arc_deg", MEMBER(camera_arc_deg)},
      {"/camera/static", MEMBER(static_cameras)},
      {"/appearance/identities", MEMBER(identities)},
      {"/appearance/lookalike_share", MEMBER(lookalike_share)},
      {"/appearance/train_identity_share", MEMBER(train_identity_share)},
      {"/appearance/humans", MEMBER(humans)},
      {"/city/layouts", MEMBER(layouts)},
      {"/city/trees_inside_max", MEMBER(trees_inside_max)},
      {"/city/props_inside_max", MEMBER(props_inside_max)},
      {"/city/cars_inside_max", MEMBER(cars_inside_max)},
      {"/city/props_around", MEMBER(props_around)},
      {"/environment/sun_elevation_deg_min", MEMBER(sun_elevation_deg_min)},
      {"/environment/sun_elevation_deg_max", MEMBER(sun_elevation_deg_max)},
      {"/environment/sun_azimuth_deg_min", MEMBER(sun_azimuth_deg_min)},
      {"/environment/sun_azimuth_deg_max", MEMBER(sun_azimuth_deg_max)},
      {"/top_view/margin_m", MEMBER(top_margin_m)},
  };
#undef MEMBER
  EXPECT_EQ(member_of.size(), fields);
  const SceneConfig c = config_from_json(j, "test");
  for (const auto& [path, member] : member_of)
    EXPECT_EQ(member(c), j.at(Json::json_pointer(path))) << path;
}

TEST(SceneConfig, DefaultsComeFromTheSchema) {
  const SceneConfig c = config_from_json(Json::object(), "test");
  for (const auto& f : config_schema()) {
    if (!f.assign) continue;
    EXPECT_EQ(c.resolved.at(Json::json_pointer(f.path)), f.default_value) << f.path;
  }
  EXPECT_EQ(c.walkers_max, 20);
  EXPECT_EQ(c.width, 1024);
  EXPECT_EQ(c.seed, 2024u);
  EXPECT_EQ(c.humans.size(), 4u);
}

TEST(SceneConfig, UnknownFieldNamesFileAndPath) {
  const auto path =
      write_temp("unknown.json", R"({"preset": "csrd2", "people": {"walkerz_max": 3}})");
  ConfigRequest r;
  r.scene_file = path.string();
  const std::string e = error_of([&] { resolve_config(r); });
  EXPECT_NE(e.find(path.string()), std::string::npos) << e;
  EXPECT_NE(e.find("/people/walkerz_max"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown field"), std::string::npos) << e;
}

TEST(SceneConfig, WrongTypeAndOutOfRangeNameTheField) {
  const auto path = write_temp("type.json", R"({"preset": "csrd2", "views": "two"})");
  ConfigRequest r;
  r.scene_file = path.string();
  std::string e = error_of([&] { resolve_config(r); });
  EXPECT_NE(e.find("/views"), std::string::npos) << e;
  EXPECT_NE(e.find("expected an integer"), std::string::npos) << e;
  EXPECT_NE(e.find(path.string()), std::string::npos) << e;

  ConfigRequest s;
  s.set = {"camera.pitch_deg_max=120"};
  e = error_of([&] { resolve_config(s); });
  EXPECT_NE(e.find("--set"), std::string::npos) << e;
  EXPECT_NE(e.find("/camera/pitch_deg_max"), std::string::npos) << e;
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;

  ConfigRequest bad_set;
  bad_set.set = {"people.walkers_max"};
  EXPECT_NE(error_of([&] { resolve_config(bad_set); }).find("key=value"), std::string::npos);
}

TEST(SceneConfig, ImpossibleCombinationsAreRejected) {
  ConfigRequest crowd;
  crowd.set = {"area.size_x_m=2", "area.size_y_m=2", "people.walkers_min=35",
               "people.walkers_max=35"};
  std::string e = error_of([&] { resolve_config(crowd); });
  EXPECT_NE(e.find("impossible request"), std::string::npos) << e;
  EXPECT_NE(e.find("/people/walkers_max"), std::string::npos) << e;

  ConfigRequest order;
  order.set = {"people.walkers_min=9", "people.walkers_max=3"};
  EXPECT_NE(error_of([&] { resolve_config(order); }).find("/people/walkers_min"),
            std::string::npos);

  ConfigRequest views;
  views.set = {"views=6"};
  EXPECT_NE(error_of([&] { resolve_config(views); }).find("exceed camera_wearers"),
            std::string::npos);

  // A frame's people are distinct identities of its split's pool.
  ConfigRequest few;
  few.set = {"appearance.identities=40"};  // test pool 20 < 25 people
  e = error_of([&] { resolve_config(few); });
  EXPECT_NE(e.find("/appearance/identities"), std::string::npos) << e;
  EXPECT_NE(e.find("split's identity pool holds 20"), std::string::npos) << e;
  few.set = {"appearance.identities=40", "appearance.train_identity_share=0"};
  EXPECT_NO_THROW(resolve_config(few));
  ConfigRequest empty_pool;
  empty_pool.set = {"appearance.train_identity_share=0.0001"};
  EXPECT_NE(error_of([&] { resolve_config(empty_pool); }).find("/appearance/train_identity_share"),
            std::string::npos);

  // The name starts the dataset id, a folder name: it cannot climb out of a cache.
  ConfigRequest escape;
  escape.set = {"name=../../../escaped"};
  e = error_of([&] { resolve_config(escape); });
  EXPECT_NE(e.find("/name"), std::string::npos) << e;

  ConfigRequest preset;
  preset.preset = "csrd9";
  EXPECT_NE(error_of([&] { resolve_config(preset); }).find("unknown preset 'csrd9'"),
            std::string::npos);
}

TEST(SceneConfig, BrokenJsonNamesTheFile) {
  const auto path = write_temp("broken.json", R"({"preset": "csrd2", "views": )");
  ConfigRequest r;
  r.scene_file = path.string();
  const std::string e = error_of([&] { resolve_config(r); });
  EXPECT_NE(e.find(path.string()), std::string::npos) << e;
  EXPECT_NE(e.find("invalid JSON"), std::string::npos) << e;
}

TEST(SceneConfig, EveryFieldIsDocumented) {
  for (const auto& f : config_schema()) {
    EXPECT_FALSE(f.doc.empty()) << f.path;
    if (f.type == FieldType::kNumber || f.type == FieldType::kInt)
      EXPECT_LE(f.min, f.max) << f.path;
  }
  EXPECT_NE(config_schema_markdown().find("`people.walkers_max`"), std::string::npos);
}

}  // namespace
}  // namespace csrd

namespace csrd {
namespace {

TEST(SceneConfig, ScenesReadmeHoldsTheCurrentFieldTable) {
  // scenes/README.md is regenerated with `csrd presets --fields`; this keeps it current.
  const std::string readme = read_file_bytes(data_dir() / "scenes" / "README.md");
  EXPECT_NE(readme.find(config_schema_markdown()), std::string::npos)
      << "scenes/README.md is stale: rerun `csrd presets --fields` and paste its table";
}

}  // namespace
}  // namespace csrd

namespace csrd {
namespace {

TEST(SceneConfig, PresetsExtendPresetsAndACycleIsAnError) {
  // A chain: scene -> ext2 -> ext1 -> csrd5; the deepest base merges first.
  const auto ext1 =
      write_temp("chain_ext1.json", R"({"preset": "csrd5", "people": {"walkers_max": 12}})");
  const auto ext2 =
      write_temp("chain_ext2.json", "{\"preset\": \"" + ext1.string() + "\", \"name\": \"deep\"}");
  ConfigRequest r;
  r.preset = ext2.string();
  const SceneConfig c = resolve_config(r);
  EXPECT_EQ(c.name, "deep");
  EXPECT_EQ(c.views, 5);  // from csrd5, two levels down
  EXPECT_EQ(c.walkers_max, 12);

  const auto a = std::filesystem::temp_directory_path() / "csrd_config_test_cycle_a.json";
  const auto b = std::filesystem::temp_directory_path() / "csrd_config_test_cycle_b.json";
  write_temp("cycle_a.json", "{\"preset\": \"" + b.string() + "\"}");
  write_temp("cycle_b.json", "{\"preset\": \"" + a.string() + "\"}");
  const auto self = std::filesystem::temp_directory_path() / "csrd_config_test_self.json";
  write_temp("self.json", "{\"preset\": \"" + self.string() + "\"}");
  for (const auto& scene : {a, self}) {
    ConfigRequest s;
    s.scene_file = scene.string();
    try {
      resolve_config(s);
      ADD_FAILURE() << scene << ": a preset cycle was accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), "/preset");
      EXPECT_NE(std::string(e.what()).find("preset cycle"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace csrd
