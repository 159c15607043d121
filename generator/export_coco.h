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
#include <map>
#include <string>
#include <vector>

#include "core/annotation.h"
#include "generator/exporter.h"

namespace csrd {

// A view's person masks from its id buffer: COCO RLE counts by subject id.
struct ViewMasks {
  int width = 0, height = 0;
  std::map<uint32_t, std::vector<uint32_t>> counts_by_id;
};

// The COCO dict of some (frame, view) images; `image_file(frame, view)` gives file_name.
// With `masks` (nullptr for a view without), each person gets `segmentation` (compressed
// RLE of its id pixels) and `area` = its mask's pixels; without, `area` is the box's.
Json coco_keypoints_json(const std::vector<FrameAnnotation>& frames, int only_view /* 0 = all */,
                         const std::function<std::string(int, int)>& image_file,
                         const std::function<const ViewMasks*(int, int)>& masks = {});

ExportSummary export_coco(const std::filesystem::path& dataset, const ExportOptions& options);

}  // namespace csrd
