#include "core/dataset_files.h"

#include "core/error.h"

namespace csrd {

std::vector<FrameAnnotation> read_dataset_frames(const std::filesystem::path& root,
                                                 const DatasetManifest& manifest,
                                                 const Split& split) {
  std::vector<FrameAnnotation> frames;
  for (const auto& mf : manifest.frames) {
    if (!split.contains(mf.split)) continue;
    const auto path = frame_annotation_path(root, mf.frame);
    FrameAnnotation f = read_frame_annotation(path);
    if (f.frame != mf.frame)
      throw InputError(path.string(), "/frame",
                       "frame " + std::to_string(f.frame) +
                           " but dataset.json lists this file as frame " +
                           std::to_string(mf.frame));
    frames.push_back(std::move(f));
  }
  if (!split.is_all() && frames.empty())
    throw InputError((root / "dataset.json").string(), "--split",
                     "the dataset has no frame of split \"" + split.name() + "\"");
  return frames;
}

std::optional<std::filesystem::path> dataset_image_path(const std::filesystem::path& root,
                                                        const DatasetManifest& manifest, int frame,
                                                        const std::string& folder) {
  if (!manifest.has_images) return std::nullopt;
  const ManifestFrame* mf = manifest.find_frame(frame);
  if (!mf) return std::nullopt;
  const std::string prefix = "images/" + folder + "/" + frame_stem(frame) + ".";
  for (const auto& [rel, sha] : mf->files_sha256)
    if (rel.rfind(prefix, 0) == 0) return root / rel;
  return std::nullopt;
}

}  // namespace csrd
