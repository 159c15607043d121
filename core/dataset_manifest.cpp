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

Json to_json(const ManifestFrame& f) {
  Json files = Json::object();
  for (const auto& [path, sha] : f.files_sha256) files[path] = sha;
  return {{"frame", f.frame}, {"split", f.split}, {"files", files}};
}

ManifestFrame manifest_frame_from_json(const JsonView& f) {
  ManifestFrame mf;
  mf.frame = f.at("frame").as_int();
  mf.split = f.at("split").as_string();
  const JsonView files = f.at("files");
  files.expect_object();
  for (auto& [path, sha] : files.json().items()) {
    const std::string value = files.at(path).as_string();  // csrd verify checks it
    if (path.empty() || path.front() == '/' || path.find("..") != std::string::npos)
      files.at(path).fail("file paths are relative to the dataset root, without '..'");
    mf.files_sha256[path] = value;
  }
  return mf;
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
  j["total_frames"] = m.total_frames;
  j["complete"] = m.complete();
  j["config"] = m.config;
  Json frames = Json::array();
  for (const auto& f : m.frames) frames.push_back(to_json(f));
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
  if (root.at("config").has("image")) {
    const JsonView image = root.at("config").at("image");
    m.image_width = image.at("width").as_int();
    m.image_height = image.at("height").as_int();
    if (m.image_width <= 0 || m.image_height <= 0) image.fail("image size must be positive");
    if (image.has("format")) m.image_format = image.at("format").as_string();
  }
  if (root.has("total_frames")) {
    m.total_frames = root.at("total_frames").as_int();
  } else {
    // Manifests written before "total_frames": the resolved config's splits.
    const JsonView splits = root.at("config").at("splits");
    m.total_frames = splits.at("train").as_int() + splits.at("test").as_int();
  }
  if (m.total_frames < 1) root.at("total_frames").fail("expected at least one frame");
  const JsonView frames = root.at("frames");
  for (size_t i = 0; i < frames.size(); ++i) {
    const JsonView f = frames.at(i);
    ManifestFrame mf = manifest_frame_from_json(f);
    if (!m.frames.empty() && m.frames.back().frame >= mf.frame)
      f.at("frame").fail("frames must be listed in increasing order without repeats");
    if (mf.frame < 0 || mf.frame >= m.total_frames)
      f.at("frame").fail("frame outside 0.." + std::to_string(m.total_frames - 1));
    m.frames.push_back(std::move(mf));
  }
  if (root.has("complete") && root.at("complete").as_bool() != m.complete())
    root.at("complete")
        .fail("says " + std::string(m.complete() ? "false" : "true") + " but " +
              std::to_string(m.frames.size()) + " of " + std::to_string(m.total_frames) +
              " frames are listed");
  return m;
}

DatasetManifest read_dataset_manifest(const std::filesystem::path& root) {
  const auto path = root / "dataset.json";
  if (!std::filesystem::exists(path))
    throw InputError(path.string(), "", "not a csrd dataset (dataset.json is missing)");
  return dataset_manifest_from_json(read_json_file(path), path.string());
}

}  // namespace csrd
