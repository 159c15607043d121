// Reading a finished dataset's files through its manifest: the frame annotations of a
// split, validated up front, and where an image of a frame lies. Every consumer of a
// dataset (detectors, exporters, the bench, the speed suite) reads it through these.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/annotation.h"
#include "core/dataset_manifest.h"
#include "core/split.h"

namespace csrd {

// The frames of a dataset (optionally only one split), read and validated up front;
// an empty split selection is an InputError naming dataset.json.
std::vector<FrameAnnotation> read_dataset_frames(const std::filesystem::path& root,
                                                 const DatasetManifest& manifest,
                                                 const Split& split);

// The dataset's image of (frame, folder) where folder is "view<k>" or "top", or nullopt
// when the dataset has no images. Its extension comes from the manifest's file list.
std::optional<std::filesystem::path> dataset_image_path(const std::filesystem::path& root,
                                                        const DatasetManifest& manifest, int frame,
                                                        const std::string& folder);

}  // namespace csrd
