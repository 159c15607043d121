#include "core/dataset_manifest.h"

#include <algorithm>
#include <cstdio>

#include "core/error.h"

namespace csrd {

std::string frame_stem(int frame) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%06d", frame);
  return buf;
}

std::filesystem::path frame_annotation_path(const std::filesystem::path& root, int frame) {
  return root / "frames" / (frame_stem(frame) + ".json");
}

const ManifestFrame* DatasetManifest::find_frame(int frame) const {
  auto it = std::lower_bound(frames.begin(), frames.end(), frame,
                             [](const ManifestFrame& f, int v) { return f.frame < v; });
  return it != frames.end() && it->frame == frame ? &*it : nullptr;
}

Json to_json(const DatasetManifest& m) {
  Json j;
  j["format_version"] = m.format_version;
  j["dataset_id"] = m.dataset_id;
  j["generator"] = "csrd";
  j["generator_version"] = m.generator_version;
  j["preset"] = m.preset;
  j["seed"] = m.seed;
  j["num_views"] = m.num_views;
  j["has_images"] = m.has_images;
  j["config"] = m.config;
  Json frames = Json::array();
  for (const auto& f : m.frames) {
    Json files = Json::object();
    for (const auto& [path, sha] : f.files_sha256) files[path] = sha;
    frames.push_back({{"frame", f.frame}, {"split", f.split}, {"files", files}});
  }
  j["frames"] = frames;
  return j;
}

DatasetManifest dataset_manifest_from_json(const Json& json, const std::string& file) {
  const JsonView root(json, file);
  root.expect_object();
  DatasetManifest m;
  m.format_version = root.at("format_version").as_int();
  if (m.format_version != kDatasetFormatVersion)
    root.at("format_version")
        .fail("unsupported dataset format version " + std::to_string(m.format_version) +
              " (this csrd reads " + std::to_string(kDatasetFormatVersion) + ")");
  m.dataset_id = root.at("dataset_id").as_string();
  m.generator_version = root.at("generator_version").as_string();
  m.preset = root.at("preset").as_string();
  const JsonView seed = root.at("seed");
  if (!seed.json().is_number_unsigned()) seed.fail("expected a non-negative integer");
  m.seed = seed.json().get<uint64_t>();
  m.num_views = root.at("num_views").as_int();
  m.has_images = root.at("has_images").as_bool();
  m.config = root.at("config").json();
  const JsonView frames = root.at("frames");
  for (size_t i = 0; i < frames.size(); ++i) {
    const JsonView f = frames.at(i);
    ManifestFrame mf;
    mf.frame = f.at("frame").as_int();
    mf.split = f.at("split").as_string();
    const JsonView files = f.at("files");
    files.expect_object();
    for (auto& [path, sha] : files.json().items())
      mf.files_sha256[path] = files.at(path).as_string();
    if (!m.frames.empty() && m.frames.back().frame >= mf.frame)
      f.at("frame").fail("frames must be listed in increasing order without repeats");
    m.frames.push_back(std::move(mf));
  }
  return m;
}

DatasetManifest read_dataset_manifest(const std::filesystem::path& root) {
  const auto path = root / "dataset.json";
  if (!std::filesystem::exists(path))
    throw InputError(path.string(), "", "not a csrd dataset (dataset.json is missing)");
  return dataset_manifest_from_json(read_json_file(path), path.string());
}

}  // namespace csrd
