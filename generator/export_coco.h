// `csrd export --format coco`: COCO person-keypoints files (docs/exports.md).
//
//   <out>/annotations/person_keypoints_<split>_view<k>.json   one per split and view
//   <out>/annotations/person_keypoints_<split>.json           all views of the split
//   <out>/images/view<k>/<frame:06d>.<ext>                    linked images (when present)
//
// image id = frame * 100 + view; annotation id = image id * 1000 + subject id, so the
// ids agree between the per-view and the all-views files.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/annotation.h"
#include "generator/export_csrd.h"

namespace csrd {

// The COCO dict of some (frame, view) images; `image_file(frame, view)` gives file_name.
Json coco_keypoints_json(const std::vector<FrameAnnotation>& frames, int only_view /* 0 = all */,
                         const std::function<std::string(int, int)>& image_file);

ExportSummary export_coco(const std::filesystem::path& dataset, const ExportOptions& options);

}  // namespace csrd
