// The scene config: a table of documented fields (path, type, unit, range, default)
// that is the single source of defaults, validation and documentation. A resolved
// config = defaults <- preset file <- user scene file <- --set overrides.
#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/json_io.h"

namespace csrd {

// Most pixels one frame may render over its first-person views and the top view.
constexpr int64_t kMaxFramePixels = int64_t{1} << 27;

enum class FieldType { kInt, kNumber, kBool, kString, kStringList };

// Typed view of a resolved config. Its members have no defaults of their own: every
// SceneConfig comes from resolve_config or config_from_json, which fill each member from
// the schema below (defaults included).
struct SceneConfig {
  std::string name;
  std::string description;
  uint64_t seed{};
  int views{};
  int train_frames{}, test_frames{};

  int width{}, height{};
  double focal_mm{}, sensor_width_mm{}, sensor_height_mm{};
  std::string image_format;
  int jpeg_quality{};
  int samples_per_pixel{};

  double area_x_m{}, area_y_m{};

  int walkers_min{}, walkers_max{}, camera_wearers{};
  double min_distance_m{}, prop_clearance_m{}, walking_share{};
  double crowd_radius_m{};  // 0 = anywhere in the area
  double height_min_m{}, height_max_m{};

  double head_turn_deg_max{}, pitch_deg_min{}, pitch_deg_max{}, roll_deg_max{};
  double camera_band{}, aim_spread_deg{}, camera_arc_deg{};
  bool static_cameras{};  // one camera rig per (layout, split)

  int identities{};
  double lookalike_share{};
  double train_identity_share{};
  std::vector<std::string> humans;  // glTF files (relative to the data dir or absolute)

  int layouts{};
  int trees_inside_max{}, props_inside_max{}, cars_inside_max{};
  int props_around{};

  double sun_elevation_deg_min{}, sun_elevation_deg_max{};
  double sun_azimuth_deg_min{}, sun_azimuth_deg_max{};

  double top_margin_m{};

  Json resolved;  // the full resolved JSON (written into the manifest)
  int total_frames() const { return train_frames + test_frames; }
  std::string split_of(int frame) const { return frame < train_frames ? "train" : "test"; }
  // Size of the train identity pool (identities [0, n)); 0 = one pool for both splits.
  int train_identities() const {
    return static_cast<int>(std::lround(train_identity_share * identities));
  }
};

struct ConfigField {
  // Writes a validated value into the field's typed member.
  using Assign = std::function<void(const Json& value, SceneConfig& config)>;

  std::string path;  // JSON pointer, e.g. "/people/walkers_max"
  FieldType type;
  Json default_value;
  double min = 0.0, max = 0.0;  // inclusive range for numbers (ignored when min > max)
  std::string unit;
  std::string doc;
  std::vector<std::string> choices;  // for strings; empty = any
  Assign assign;                     // empty for fields consumed while resolving ("/preset")
};

// One entry per field: the source of parsing, defaults, the typed struct and the docs.
const std::vector<ConfigField>& config_schema();
// Markdown table of every field (used by `csrd presets --fields` and the docs).
std::string config_schema_markdown();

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
