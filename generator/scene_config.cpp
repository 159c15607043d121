#include "generator/scene_config.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>

#include "core/error.h"
#include "core/output_paths.h"
#include "core/safe_name.h"

namespace csrd {

namespace {

// Each builder binds a field to its typed member, so the table alone holds the
// path, type, range, default and meaning of a field.
template <typename T>
ConfigField::Assign assign_to(T SceneConfig::*member) {
  return [member](const Json& value, SceneConfig& config) { config.*member = value.get<T>(); };
}
ConfigField num(double SceneConfig::*member, std::string path, double def, double lo, double hi,
                std::string unit, std::string doc) {
  return {std::move(path),  FieldType::kNumber, def, lo, hi, std::move(unit), std::move(doc), {},
          assign_to(member)};
}
template <typename Int>
ConfigField integer(Int SceneConfig::*member, std::string path, Int def, double lo, double hi,
                    std::string unit, std::string doc) {
  return {std::move(path),  FieldType::kInt, def, lo, hi, std::move(unit), std::move(doc), {},
          assign_to(member)};
}
ConfigField flag(bool SceneConfig::*member, std::string path, bool def, std::string doc) {
  return {std::move(path), FieldType::kBool, def, 1, 0, "", std::move(doc), {}, assign_to(member)};
}
ConfigField text(std::string SceneConfig::*member, std::string path, std::string def,
                 std::string doc, std::vector<std::string> choices = {}) {
  return {std::move(path),
          FieldType::kString,
          def,
          1,
          0,
          "",
          std::move(doc),
          std::move(choices),
          member ? assign_to(member) : nullptr};
}
ConfigField paths(std::vector<std::string> SceneConfig::*member, std::string path,
                  std::vector<std::string> def, std::string doc) {
  return {std::move(path),  FieldType::kStringList, def, 1, 0, "", std::move(doc), {},
          assign_to(member)};
}

}  // namespace

const std::vector<ConfigField>& config_schema() {
  static const std::vector<ConfigField> schema = {
      text(&SceneConfig::name, "/name", "custom",
           "Name of the scene config (presets: csrd2, csrd5)"),
      text(&SceneConfig::description, "/description", "", "Free text"),
      // Consumed while resolving (the chain of bases), so it has no typed member.
      text(nullptr, "/preset", "",
           "Base preset this file extends (a preset name or a JSON file; presets may extend "
           "presets, no cycles)"),
      integer(&SceneConfig::seed, "/seed", uint64_t{2024}, 0, 4294967295.0, "",
              "Dataset seed; frame f draws from the stream (seed, f)"),
      integer(&SceneConfig::views, "/views", 2, 1, 25, "",
              "Rendered first-person views per frame (worn by the first camera wearers)"),
      integer(&SceneConfig::train_frames, "/splits/train", 1000, 0, 1e7, "frames",
              "Training frames (numbered first)"),
      integer(&SceneConfig::test_frames, "/splits/test", 1000, 0, 1e7, "frames",
              "Test frames (numbered after the training frames)"),
      integer(&SceneConfig::width, "/image/width", 1024, 16, 8192, "px", "FPV and top image width"),
      integer(&SceneConfig::height, "/image/height", 768, 16, 8192, "px",
              "FPV and top image height"),
      num(&SceneConfig::focal_mm, "/image/focal_mm", 5.7, 0.5, 100, "mm",
          "Focal length; fx = width * focal_mm / sensor_width_mm (LocoNet's assumption)"),
      num(&SceneConfig::sensor_width_mm, "/image/sensor_width_mm", 7.2, 0.5, 100, "mm",
          "Sensor width"),
      num(&SceneConfig::sensor_height_mm, "/image/sensor_height_mm", 5.4, 0.5, 100, "mm",
          "Sensor height; fy = height * focal_mm / sensor_height_mm"),
      text(&SceneConfig::image_format, "/image/format", "jpg", "RGB image file format",
           {"jpg", "png"}),
      integer(&SceneConfig::jpeg_quality, "/image/jpeg_quality", 92, 1, 100, "", "JPEG quality"),
      integer(&SceneConfig::samples_per_pixel, "/image/samples_per_pixel", 4, 1, 64, "",
              "Stratified anti-aliasing samples per pixel (RGB only; ids use the pixel centre)"),
      num(&SceneConfig::area_x_m, "/area/size_x_m", 25, 2, 500, "m",
          "Registration area extent along world x (centred on the origin)"),
      num(&SceneConfig::area_y_m, "/area/size_y_m", 25, 2, 500, "m",
          "Registration area extent along world y"),
      integer(&SceneConfig::walkers_min, "/people/walkers_min", 5, 0, 500, "",
              "Fewest free walkers per frame"),
      integer(&SceneConfig::walkers_max, "/people/walkers_max", 20, 0, 500, "",
              "Most free walkers per frame"),
      integer(&SceneConfig::camera_wearers, "/people/camera_wearers", 5, 1, 25, "",
              "People wearing a head camera (>= views); they are subjects too"),
      num(&SceneConfig::min_distance_m, "/people/min_distance_m", 0.7, 0.3, 10, "m",
          "Least distance between two people's ground points (bodies never overlap either)"),
      num(&SceneConfig::prop_clearance_m, "/people/prop_clearance_m", 0.2, 0, 5, "m",
          "Least gap between a body and a prop or building"),
      num(&SceneConfig::walking_share, "/people/walking_share", 0.6, 0, 1, "",
          "Share of people walking (the rest stand)"),
      num(&SceneConfig::crowd_radius_m, "/people/crowd_radius_m", 0, 0, 500, "m",
          "Everyone but the rendered cameras stands within this distance of the cameras' "
          "common focus (inside the area); 0 = anywhere in the area"),
      num(&SceneConfig::height_min_m, "/people/height_min_m", 1.5, 1.0, 2.2, "m",
          "Shortest body height"),
      num(&SceneConfig::height_max_m, "/people/height_max_m", 1.95, 1.0, 2.2, "m",
          "Tallest body height"),
      num(&SceneConfig::head_turn_deg_max, "/camera/head_turn_deg_max", 15, 0, 90, "deg",
          "Camera yaw = wearer's facing + a head turn drawn in [-max, max]"),
      num(&SceneConfig::pitch_deg_min, "/camera/pitch_deg_min", -4, -89, 89, "deg",
          "Lowest camera pitch (negative = looking down)"),
      num(&SceneConfig::pitch_deg_max, "/camera/pitch_deg_max", 2, -89, 89, "deg",
          "Highest camera pitch"),
      num(&SceneConfig::roll_deg_max, "/camera/roll_deg_max", 2, 0, 45, "deg",
          "Camera roll drawn in [-max, max]"),
      num(&SceneConfig::camera_band, "/camera/band", 0.35, 0.0, 0.5, "",
          "Camera wearers stand this share of the area's half-size or less from its edge"),
      num(&SceneConfig::aim_spread_deg, "/camera/aim_spread_deg", 20, 0, 180, "deg",
          "Wearers face a common focus point near the centre, +- this spread"),
      num(&SceneConfig::camera_arc_deg, "/camera/arc_deg", 200, 0, 360, "deg",
          "Rendered cameras stand around the focus within an arc of this size"),
      flag(&SceneConfig::static_cameras, "/camera/static", false,
           "Static cameras, as WILDTRACK's and MultiviewX's: the rendered cameras' wearers stand "
           "still at the same places with the same pose in every frame of a city layout and split "
           "(city.layouts = 1: one rig for the whole dataset); everyone else changes per frame"),
      integer(&SceneConfig::identities, "/appearance/identities", 1266, 1, 100000, "",
              "Distinct reproducible identities (PersonX has 1,266)"),
      num(&SceneConfig::lookalike_share, "/appearance/lookalike_share", 0.15, 0, 1, "",
          "Share of identities that copy another identity's clothing (of their own pool)"),
      num(&SceneConfig::train_identity_share, "/appearance/train_identity_share", 0.5, 0, 0.95, "",
          "Share of the identities in the train pool: train frames draw from it, test frames "
          "from the rest, so no person appears in both splits (as in Market-1501); 0 = one "
          "pool for both splits"),
      paths(&SceneConfig::humans, "/appearance/humans",
            {"assets/humans/human_slim_short.gltf", "assets/humans/human_slim_long.gltf",
             "assets/humans/human_broad_short.gltf", "assets/humans/human_broad_long.gltf"},
            "Rigged glTF humanoids (Mixamo joint names; see assets/README.md), relative to the "
            "data dir or absolute"),
      integer(&SceneConfig::layouts, "/city/layouts", 16, 1, 100000, "",
              "Distinct city layouts; frame f stands in layout (seed, f) mod layouts"),
      integer(&SceneConfig::trees_inside_max, "/city/trees_inside_max", 3, 0, 50, "",
              "Most trees inside the area"),
      integer(&SceneConfig::props_inside_max, "/city/props_inside_max", 6, 0, 100, "",
              "Most street furniture items (benches, bins, lamps, bollards) inside the area"),
      integer(&SceneConfig::cars_inside_max, "/city/cars_inside_max", 2, 0, 20, "",
              "Most parked cars on the area's road"),
      integer(&SceneConfig::props_around, "/city/props_around", 40, 0, 1000, "",
              "Trees, lamps and cars around the area"),
      num(&SceneConfig::sun_elevation_deg_min, "/environment/sun_elevation_deg_min", 25, 5, 90,
          "deg", "Lowest sun elevation"),
      num(&SceneConfig::sun_elevation_deg_max, "/environment/sun_elevation_deg_max", 70, 5, 90,
          "deg", "Highest sun elevation"),
      num(&SceneConfig::sun_azimuth_deg_min, "/environment/sun_azimuth_deg_min", -180, -180, 180,
          "deg", "Sun heading range start"),
      num(&SceneConfig::sun_azimuth_deg_max, "/environment/sun_azimuth_deg_max", 180, -180, 180,
          "deg", "Sun heading range end"),
      num(&SceneConfig::top_margin_m, "/top_view/margin_m", 2, 0, 100, "m",
          "Top view covers the area plus this margin on every side"),
  };
  return schema;
}

std::string config_schema_markdown() {
  std::ostringstream out;
  out << "| field | type | unit | range | default | meaning |\n|---|---|---|---|---|---|\n";
  for (const auto& f : config_schema()) {
    const char* type = f.type == FieldType::kInt      ? "int"
                       : f.type == FieldType::kNumber ? "number"
                       : f.type == FieldType::kBool   ? "bool"
                       : f.type == FieldType::kString ? "string"
                                                      : "list of strings";
    std::string range;
    if ((f.type == FieldType::kInt || f.type == FieldType::kNumber) && f.min <= f.max) {
      std::ostringstream r;
      r << f.min << " .. " << f.max;
      range = r.str();
    } else if (!f.choices.empty()) {
      for (size_t i = 0; i < f.choices.size(); ++i) range += (i ? ", " : "") + f.choices[i];
    }
    std::string def = f.default_value.dump();
    std::string key = f.path.substr(1);
    std::replace(key.begin(), key.end(), '/', '.');
    out << "| `" << key << "` | " << type << " | " << f.unit << " | " << range << " | `" << def
        << "` | " << f.doc << " |\n";
  }
  return out.str();
}

std::filesystem::path data_dir() {
  if (const char* env = std::getenv("CSRD_DATA_DIR"); env && *env) return env;
  return CSRD_DEFAULT_DATA_DIR;
}

std::filesystem::path resolve_data_path(const std::string& name) {
  const std::filesystem::path p(name);
  return p.is_absolute() ? p : data_dir() / p;
}

std::vector<std::string> preset_names() {
  std::vector<std::string> names;
  const auto dir = data_dir() / "scenes";
  if (std::filesystem::is_directory(dir))
    for (const auto& e : std::filesystem::directory_iterator(dir))
      if (e.path().extension() == ".json") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::filesystem::path preset_path(const std::string& preset) {
  if (preset.find('/') != std::string::npos ||
      (preset.size() > 5 && preset.substr(preset.size() - 5) == ".json"))
    return preset;
  const auto path = data_dir() / "scenes" / (preset + ".json");
  if (!std::filesystem::exists(path)) {
    std::string known;
    for (const auto& n : preset_names()) known += (known.empty() ? "" : ", ") + n;
    throw InputError("--preset", "", "unknown preset '" + preset + "' (known: " + known + ")");
  }
  return path;
}

namespace {

const ConfigField* find_field(const std::string& path) {
  for (const auto& f : config_schema())
    if (f.path == path) return &f;
  return nullptr;
}

bool is_group(const std::string& path) {
  for (const auto& f : config_schema())
    if (f.path.rfind(path + "/", 0) == 0) return true;
  return false;
}

// Merges `overlay` (from `source`) into `base`, rejecting unknown keys and recording
// which source set each field so later errors can name it.
void merge_checked(Json& base, const Json& overlay, const std::string& source,
                   const std::string& prefix, std::map<std::string, std::string>& origin) {
  if (!overlay.is_object())
    throw InputError(source, prefix.empty() ? "/" : prefix, "expected an object");
  for (auto& [key, value] : overlay.items()) {
    const std::string path = prefix + "/" + key;
    if (find_field(path)) {
      base[key] = value;
      origin[path] = source;
    } else if (is_group(path)) {
      if (!base.contains(key)) base[key] = Json::object();
      merge_checked(base[key], value, source, path, origin);
    } else {
      throw InputError(source, path, "unknown field (see `csrd presets --fields` for the list)");
    }
  }
}

constexpr size_t kMaxStringListEntries = 64;

Json defaults_json() {
  Json j = Json::object();
  for (const auto& f : config_schema()) {
    if (f.path == "/preset") continue;
    j[Json::json_pointer(f.path)] = f.default_value;
  }
  return j;
}

Json parse_set_value(const std::string& text) {
  // Accepts JSON literals (numbers, true/false, arrays); anything else is a string.
  // (A number beyond the double range stays a string too, and fails the type check.)
  check_json_depth(text, "--set");
  try {
    return Json::parse(text);
  } catch (const nlohmann::json::exception&) {
    return Json(text);
  }
}

std::string source_of(const std::map<std::string, std::string>& origin, const std::string& path,
                      const std::string& fallback) {
  auto it = origin.find(path);
  return it == origin.end() ? fallback : it->second;
}

SceneConfig typed_config(const Json& merged, const std::map<std::string, std::string>& origin,
                         const std::string& fallback_source) {
  // Type and range checks for every field.
  for (const auto& f : config_schema()) {
    const Json::json_pointer ptr(f.path);
    if (!merged.contains(ptr)) continue;
    const JsonView v(merged.at(ptr), source_of(origin, f.path, fallback_source), f.path);
    switch (f.type) {
      case FieldType::kInt: {
        if (!v.json().is_number_integer()) v.fail("expected an integer");
        const double x = v.json().get<double>();
        if (f.min <= f.max && (x < f.min || x > f.max)) {
          std::ostringstream m;
          m << "value " << v.json().dump() << " is out of range [" << f.min << ", " << f.max << "]";
          v.fail(m.str());
        }
        break;
      }
      case FieldType::kNumber: {
        const double x = v.as_number();
        if (f.min <= f.max && (x < f.min || x > f.max)) {
          std::ostringstream m;
          m << "value " << x << (f.unit.empty() ? "" : " " + f.unit) << " is out of range ["
            << f.min << ", " << f.max << "]";
          v.fail(m.str());
        }
        break;
      }
      case FieldType::kBool:
        v.as_bool();
        break;
      case FieldType::kString: {
        const std::string s = v.as_string();
        if (!f.choices.empty() &&
            std::find(f.choices.begin(), f.choices.end(), s) == f.choices.end()) {
          std::string c;
          for (const auto& x : f.choices) c += (c.empty() ? "" : ", ") + x;
          v.fail("'" + s + "' is not one of: " + c);
        }
        break;
      }
      case FieldType::kStringList:
        v.expect_array();
        if (v.size() == 0) v.fail("expected at least one entry");
        // Each entry is a file to load (a glTF human): a handful, each a real path.
        if (v.size() > kMaxStringListEntries)
          v.fail(std::to_string(v.size()) + " entries; at most " +
                 std::to_string(kMaxStringListEntries));
        for (size_t i = 0; i < v.size(); ++i)
          if (v.at(i).as_string().empty()) v.at(i).fail("empty path: name a file");
        break;
    }
  }
  auto fail = [&](const std::string& path, const std::string& msg) {
    throw InputError(source_of(origin, path, fallback_source), path, msg);
  };

  SceneConfig c;
  c.resolved = merged;
  for (const auto& f : config_schema())
    if (f.assign) f.assign(merged.at(Json::json_pointer(f.path)), c);
  // The name starts the dataset id, a folder name in caches.
  if (const std::string why = unsafe_name_reason(c.name); !why.empty())
    fail("/name", "'" + c.name + "' " + why +
                      ": the name becomes a folder name, so it uses letters, digits and _ . + - "
                      "only (at most 64, not starting with . or -)");

  // Combinations.
  if (c.walkers_min > c.walkers_max)
    fail("/people/walkers_min", "walkers_min (" + std::to_string(c.walkers_min) +
                                    ") is larger than walkers_max (" +
                                    std::to_string(c.walkers_max) + ")");
  if (c.views > c.camera_wearers)
    fail("/views", "views (" + std::to_string(c.views) + ") exceed camera_wearers (" +
                       std::to_string(c.camera_wearers) + "): every view is worn by a person");
  {
    // Render buffers grow with the pixels, per worker thread (about 23 bytes each at csrd2's
    // settings): cap a frame's pixels (views and top view) before anything is allocated.
    const double frame_pixels = double(c.views + 1) * c.width * c.height;
    if (frame_pixels > double(kMaxFramePixels))
      fail("/image/width", std::to_string(c.views) + " views + the top view at " +
                               std::to_string(c.width) + "x" + std::to_string(c.height) + " are " +
                               std::to_string(static_cast<int64_t>(frame_pixels)) +
                               " pixels per frame; at most " + std::to_string(kMaxFramePixels));
  }
  if (c.height_min_m > c.height_max_m) fail("/people/height_min_m", "height_min_m > height_max_m");
  if (c.pitch_deg_min > c.pitch_deg_max)
    fail("/camera/pitch_deg_min", "pitch_deg_min > pitch_deg_max");
  if (c.sun_elevation_deg_min > c.sun_elevation_deg_max)
    fail("/environment/sun_elevation_deg_min", "sun_elevation_deg_min > sun_elevation_deg_max");
  if (c.sun_azimuth_deg_min > c.sun_azimuth_deg_max)
    fail("/environment/sun_azimuth_deg_min", "sun_azimuth_deg_min > sun_azimuth_deg_max");
  if (c.total_frames() <= 0) fail("/splits/test", "the dataset must have at least one frame");
  // Packing bound: discs of diameter min_distance cannot cover more than ~half the area
  // with random placement, so a denser request is impossible, not merely slow.
  const int people_max = c.walkers_max + c.camera_wearers;
  const double disc_area = 3.14159265358979323846 * 0.25 * c.min_distance_m * c.min_distance_m;
  const double area = c.area_x_m * c.area_y_m;
  if (people_max * disc_area > 0.5 * area) {
    std::ostringstream m;
    m << "impossible request: " << people_max << " people (walkers_max + camera_wearers) at least "
      << c.min_distance_m << " m apart do not fit in a " << c.area_x_m << " m x " << c.area_y_m
      << " m area (at most " << static_cast<int>(0.5 * area / disc_area) << " fit)";
    fail("/people/walkers_max", m.str());
  }
  // A frame's people are distinct identities of its split's pool.
  const int train_pool = c.train_identities();
  if (c.train_identity_share > 0 && train_pool == 0)
    fail("/appearance/train_identity_share",
         "leaves no identity of " + std::to_string(c.identities) + " in the train pool");
  auto check_pool = [&](int frames, int pool, const std::string& split) {
    if (frames > 0 && pool < people_max)
      fail("/appearance/identities",
           "the " + split + " split's identity pool holds " + std::to_string(pool) +
               " identities (identities split by train_identity_share), fewer than the " +
               std::to_string(people_max) + " people a frame may hold");
  };
  check_pool(c.train_frames, train_pool ? train_pool : c.identities, "train");
  check_pool(c.test_frames, c.identities - train_pool, "test");
  return c;
}

}  // namespace

SceneConfig config_from_json(const Json& merged_in, const std::string& source) {
  Json merged = defaults_json();
  std::map<std::string, std::string> origin;
  merge_checked(merged, merged_in, source, "", origin);
  merged.erase("preset");
  return typed_config(merged, origin, source);
}

SceneConfig resolve_config(const ConfigRequest& request) {
  Json merged = defaults_json();
  std::map<std::string, std::string> origin;

  std::string preset = request.preset;
  Json scene;
  std::string scene_source;
  if (!request.scene_file.empty()) {
    scene_source = request.scene_file;
    scene = read_json_file(request.scene_file, kMaxConfigFileBytes);
    if (!scene.is_object()) throw InputError(scene_source, "/", "expected a JSON object");
    if (scene.contains("preset")) {
      if (!scene["preset"].is_string())
        throw InputError(scene_source, "/preset", "expected a string");
      preset = scene["preset"].get<std::string>();
    }
  }
  if (!preset.empty()) {
    // A preset may extend another ("preset": "<name or file>"): the deepest base merges
    // first. Following the chain from the scene file, a file seen twice is a cycle.
    namespace fs = std::filesystem;
    std::vector<fs::path> seen;
    std::string trail;
    if (!scene_source.empty()) seen.push_back(resolved_path(scene_source)), trail = scene_source;
    std::vector<std::pair<std::string, Json>> chain;
    for (std::string next = preset; !next.empty();) {
      const fs::path path = preset_path(next);
      trail += (trail.empty() ? "" : " -> ") + path.string();
      const std::string referrer = chain.empty() ? scene_source : chain.back().first;
      if (std::find(seen.begin(), seen.end(), resolved_path(path)) != seen.end())
        throw InputError(referrer.empty() ? "--preset" : referrer, "/preset",
                         "preset cycle: " + trail);
      if (chain.size() >= 16)
        throw InputError(path.string(), "/preset", "presets extend each other more than 16 deep");
      seen.push_back(resolved_path(path));
      Json base = read_json_file(path, kMaxConfigFileBytes);
      if (!base.is_object()) throw InputError(path.string(), "/", "expected a JSON object");
      next.clear();
      if (base.contains("preset")) {
        if (!base["preset"].is_string())
          throw InputError(path.string(), "/preset", "expected a string");
        next = base["preset"].get<std::string>();
        base.erase("preset");
      }
      chain.emplace_back(path.string(), std::move(base));
    }
    for (auto it = chain.rbegin(); it != chain.rend(); ++it)
      merge_checked(merged, it->second, it->first, "", origin);
  }
  if (!scene.is_null()) merge_checked(merged, scene, scene_source, "", origin);
  merged.erase("preset");

  for (const std::string& assignment : request.set) {
    const auto eq = assignment.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError("--set", assignment, "expected key=value, e.g. people.walkers_max=12");
    std::string key = assignment.substr(0, eq);
    std::string path = "/" + key;
    std::replace(path.begin(), path.end(), '.', '/');
    if (!find_field(path))
      throw InputError("--set", path, "unknown field (see `csrd presets --fields`)");
    merged[Json::json_pointer(path)] = parse_set_value(assignment.substr(eq + 1));
    origin[path] = "--set";
  }
  if (request.seed) {
    merged["seed"] = *request.seed;
    origin["/seed"] = "--seed";
  }
  if (request.frames) {
    if (*request.frames <= 0) throw InputError("--frames", "", "must be positive");
    // The splits are not validated yet (typed_config does that); read them typed.
    const std::string fallback = preset.empty() ? "config" : preset_path(preset).string();
    auto split = [&](const std::string& name) {
      const std::string path = "/splits/" + name;
      const std::string source = source_of(origin, path, fallback);
      const int n = JsonView(merged.at(Json::json_pointer(path)), source, path).as_int();
      // --frames replaces the sizes, so typed_config would never see a negative one.
      if (n < 0) throw InputError(source, path, "must not be negative, got " + std::to_string(n));
      return n;
    };
    const int train = split("train"), test = split("test");
    const double total = double(train) + double(test);
    const double train_share = total > 0 ? train / total : 0.0;
    const int new_train = static_cast<int>(std::lround(*request.frames * train_share));
    merged["splits"]["train"] = new_train;
    merged["splits"]["test"] = *request.frames - new_train;
    origin["/splits/train"] = origin["/splits/test"] = "--frames";
  }
  return typed_config(merged, origin, preset.empty() ? "config" : preset_path(preset).string());
}

}  // namespace csrd
