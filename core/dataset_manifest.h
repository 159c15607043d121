// dataset.json: what a dataset is (resolved config, seed, generator version), which
// frames it holds with their split, and the SHA-256 of every file. Written last, by
// DatasetProgress::finish (core/dataset_progress.h).
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/json_io.h"

namespace csrd {

constexpr int kDatasetFormatVersion = 1;

struct ManifestFrame {
  int frame = 0;
  std::string split = "test";
  std::map<std::string, std::string> files_sha256;  // path relative to the dataset root
};

struct DatasetManifest {
  int format_version = kDatasetFormatVersion;
  std::string dataset_id;  // "<preset>-<12 hex>": a hash of (resolved config, seed, version)
  std::string generator_version;
  uint64_t seed = 0;
  std::string preset;
  int num_views = 0;
  bool has_images = false;
  int total_frames = 0;  // frames of the whole dataset (train + test)
  Json config;           // the resolved config the dataset was made with
  // Typed copies of config/image, so that readers need not walk the config JSON: the size
  // of every rendered view and the RGB files' extension ("jpg", "png"); 0 and "" when the
  // config has no image section.
  int image_width = 0, image_height = 0;
  std::string image_format;
  std::vector<ManifestFrame> frames;  // sorted by frame

  const ManifestFrame* find_frame(int frame) const;
  // Every frame 0..total_frames-1 is listed. Written as "complete"; a dataset made of
  // some frame ranges or one shard says false.
  bool complete() const { return static_cast<int>(frames.size()) == total_frames; }
};

// "000012"
std::string frame_stem(int frame);
std::filesystem::path frame_annotation_path(const std::filesystem::path& root, int frame);

Json to_json(const ManifestFrame& frame);  // {frame, split, files}
ManifestFrame manifest_frame_from_json(const JsonView& view);
Json to_json(const DatasetManifest& manifest);
DatasetManifest dataset_manifest_from_json(const Json& json, const std::string& file);
// Reads <root>/dataset.json.
DatasetManifest read_dataset_manifest(const std::filesystem::path& root);

}  // namespace csrd
