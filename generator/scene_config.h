// The scene config: a table of documented fields (path, type, unit, range, default)
// that is the single source of defaults, validation and documentation. A resolved
// config = defaults <- preset file <- user scene file <- --set overrides.
#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/json_io.h"

namespace csrd {

// Most pixels one frame may render over its first-person views and the top view.
constexpr int64_t kMaxFramePixels = int64_t{1} << 27;

enum class FieldType { kInt, kNumber, kBool, kString, kStringList };

struct ConfigField {
  std::string path;  // JSON pointer, e.g. "/people/walkers_max"
  FieldType type;
  Json default_value;
  double min = 0.0, max = 0.0;  // inclusive range for numbers (ignored when min > max)
  std::string unit;
  std::string doc;
  std::vector<std::string> choices;  // for strings; empty = any
};

const std::vector<ConfigField>& config_schema();
// Markdown table of every field (used by `csrd presets --fields` and the docs).
std::string config_schema_markdown();

// Typed view of a resolved config.
struct SceneConfig {
  std::string name;
  std::string description;
  uint64_t seed = 0;
  int views = 2;
  int train_frames = 0, test_frames = 0;

  int width = 1024, height = 768;
  double focal_mm = 5.7, sensor_width_mm = 7.2, sensor_height_mm = 5.4;
  std::string image_format = "jpg";
  int jpeg_quality = 92;
  int samples_per_pixel = 4;

  double area_x_m = 25.0, area_y_m = 25.0;

  int walkers_min = 5, walkers_max = 20, camera_wearers = 5;
  double min_distance_m = 0.7, prop_clearance_m = 0.2, walking_share = 0.6;
  double crowd_radius_m = 0.0;  // 0 = anywhere in the area
  double height_min_m = 1.5, height_max_m = 1.95;

  double head_turn_deg_max = 15.0, pitch_deg_min = -4.0, pitch_deg_max = 2.0, roll_deg_max = 2.0;
  double camera_band = 0.35, aim_spread_deg = 20.0, camera_arc_deg = 200.0;
  bool static_cameras = false;  // one camera rig per (layout, split)

  int identities = 1266;
  double lookalike_share = 0.15;
  double train_identity_share = 0.5;
  std::vector<std::string> humans;  // glTF files (relative to the data dir or absolute)

  int layouts = 16;
  int trees_inside_max = 3, props_inside_max = 6, cars_inside_max = 2;
  int props_around = 40;

  double sun_elevation_deg_min = 25.0, sun_elevation_deg_max = 70.0;
  double sun_azimuth_deg_min = -180.0, sun_azimuth_deg_max = 180.0;

  double top_margin_m = 2.0;

  Json resolved;  // the full resolved JSON (written into the manifest)
  int total_frames() const { return train_frames + test_frames; }
  std::string split_of(int frame) const { return frame < train_frames ? "train" : "test"; }
  // Size of the train identity pool (identities [0, n)); 0 = one pool for both splits.
  int train_identities() const {
    return static_cast<int>(std::lround(train_identity_share * identities));
  }
};

// Where scenes/ and assets/ live: $CSRD_DATA_DIR, else the source tree csrd was built from.
std::filesystem::path data_dir();
std::filesystem::path preset_path(const std::string& preset_or_path);
// A config's file reference: absolute as given, else relative to data_dir().
std::filesystem::path resolve_data_path(const std::string& name);
std::vector<std::string> preset_names();

struct ConfigRequest {
  std::string preset = "csrd2";  // name in scenes/ or a path to a JSON file
  std::string scene_file;        // optional user scene file (may name its own "preset")
  std::vector<std::string> set;  // "people.walkers_max=12" overrides
  std::optional<int> frames;     // scales the splits to this many frames in all
  std::optional<uint64_t> seed;
};

// Resolves and validates; throws InputError naming the file and the JSON path.
SceneConfig resolve_config(const ConfigRequest& request);
// Validates an already merged JSON document (source names the file for errors).
SceneConfig config_from_json(const Json& merged, const std::string& source);

}  // namespace csrd
