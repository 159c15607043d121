// `csrd generate`: frames in parallel (results independent of the thread count), each
// file written atomically, the manifest written last with every file's SHA-256.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "core/dataset_manifest.h"
#include "generator/scene_config.h"

namespace csrd {

struct GenerateOptions {
  std::filesystem::path out;
  bool images = true;
  std::optional<std::pair<int, int>> frame_range;  // [first, last) ; default all frames
  bool overwrite = false;                          // replace a dataset of another id in `out`
};

struct GenerateSummary {
  std::string dataset_id;
  int frames = 0;
  int people = 0;
  int view_annotations = 0;
  int images = 0;
  double seconds = 0.0;
};

// "<name>-<12 hex>" from the resolved config, seed, generator version, image mode and
// the bytes of the human assets (a changed glTF makes another dataset).
std::string dataset_id(const SceneConfig& config, bool images);
// SHA-256 of each human glTF named by the config and of its external buffers.
std::map<std::string, std::string> human_asset_checksums(const SceneConfig& config);

// progress(done, total) is called from worker threads, serialised.
GenerateSummary generate_dataset(const SceneConfig& config, const GenerateOptions& options,
                                 const std::function<void(int, int)>& progress = {});

// Parses "a:b" (frames a..b-1).
std::pair<int, int> parse_frame_range(const std::string& text);

}  // namespace csrd
