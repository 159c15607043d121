#include "generator/export_coco.h"

#include <functional>
#include <map>
#include <set>

#include "core/coco.h"
#include "core/coco_rle.h"
#include "core/dataset_files.h"
#include "core/error.h"
#include "generator/detector_model.h"
#include "generator/image_io.h"

namespace csrd {
namespace {
namespace fs = std::filesystem;

Json categories_json() {
  Json names = Json::array(), skeleton = Json::array();
  for (const auto& n : coco_joint_names()) names.push_back(std::string(n));
  for (const auto& [a, b] : coco_skeleton_1based()) skeleton.push_back(Json::array({a, b}));
  return Json::array({{{"id", 1},
                       {"name", "person"},
                       {"supercategory", "person"},
                       {"keypoints", names},
                       {"skeleton", skeleton}}});
}
}  // namespace

Json coco_keypoints_json(const std::vector<FrameAnnotation>& frames, int only_view,
                         const std::function<std::string(int, int)>& image_file,
                         const std::function<const ViewMasks*(int, int)>& masks) {
  Json images = Json::array(), annotations = Json::array();
  for (const auto& f : frames) {
    for (const auto& v : f.views) {
      if (only_view && v.view != only_view) continue;
      const CameraAnnotation* cam = f.find_camera(v.view);
      const ViewMasks* view_masks = masks ? masks(f.frame, v.view) : nullptr;
      const int64_t image_id = int64_t(f.frame) * 100 + v.view;
      images.push_back({{"id", image_id},
                        {"file_name", image_file(f.frame, v.view)},
                        {"width", cam->camera.width},
                        {"height", cam->camera.height},
                        {"frame", f.frame},
                        {"view", v.view},
                        {"split", f.split}});
      for (const auto& a : v.annotations) {
        Box b;
        if (!detector_visible_box(a, cam->camera, b)) continue;
        Json kps = Json::array();
        int n = 0;
        for (const auto& k : a.keypoints) {
          // COCO: (0, 0, 0) for joints outside the image; v = 1 labelled but hidden, 2 visible.
          if (k.vis == kOutsideImage) {
            kps.push_back(0), kps.push_back(0), kps.push_back(0);
          } else {
            kps.push_back(k.u), kps.push_back(k.v), kps.push_back(k.vis);
            ++n;
          }
        }
        const SubjectAnnotation* s = f.find_subject(a.id);
        const double w = b[2] - b[0], h = b[3] - b[1];
        Json ann = {{"id", image_id * 1000 + a.id},
                    {"image_id", image_id},
                    {"category_id", 1},
                    {"keypoints", kps},
                    {"num_keypoints", n},
                    {"bbox", Json::array({b[0], b[1], w, h})},
                    {"area", w * h},
                    {"iscrowd", 0},
                    {"track_id", a.id},
                    {"subject_id", a.id},
                    {"identity", s ? s->identity : -1},
                    {"is_camera_wearer", s ? s->is_camera_wearer : false},
                    {"truncated", a.truncated}};
        ann["visible_fraction"] = a.visible_fraction ? Json(*a.visible_fraction) : Json(nullptr);
        if (view_masks) {
          // The person's pixels in the id buffer: the mask COCO's mask AP and OKS scale use.
          const auto it = view_masks->counts_by_id.find(static_cast<uint32_t>(a.id));
          const std::vector<uint32_t> empty = {
              static_cast<uint32_t>(view_masks->width * view_masks->height)};
          const std::vector<uint32_t>& counts =
              it == view_masks->counts_by_id.end() ? empty : it->second;
          uint64_t pixels = 0;
          for (size_t i = 1; i < counts.size(); i += 2) pixels += counts[i];
          ann["segmentation"] = {{"size", Json::array({view_masks->height, view_masks->width})},
                                 {"counts", coco_rle_string(counts)}};
          ann["area"] = pixels;
        }
        annotations.push_back(std::move(ann));
      }
    }
  }
  return {{"info",
           {{"description", "csrd synthetic dataset, COCO person keypoints"}, {"version", "1.0"}}},
          {"licenses", Json::array()},
          {"images", images},
          {"annotations", annotations},
          {"categories", categories_json()}};
}

ExportSummary export_coco(const fs::path& root, const ExportOptions& options) {
  const DatasetManifest manifest = read_dataset_manifest(root);
  const std::vector<FrameAnnotation> frames = read_dataset_frames(root, manifest, options.split);
  std::map<std::string, std::vector<FrameAnnotation>> by_split;
  for (const auto& f : frames) by_split[f.split].push_back(f);
  // file_name: the image under <out>/images (linked there when the dataset has images).
  const std::string ext = "." + (manifest.image_format.empty() ? "jpg" : manifest.image_format);
  const auto image_file = [&](int frame, int view) {
    const auto src = dataset_image_path(root, manifest, frame, "view" + std::to_string(view));
    return "view" + std::to_string(view) + "/" + frame_stem(frame) +
           (src ? src->extension().string() : ext);
  };
  // Person masks from the id buffers, each view read once.
  std::map<std::pair<int, int>, ViewMasks> view_masks;
  if (manifest.has_images)
    for (const auto& f : frames)
      for (int k = 1; k <= manifest.num_views; ++k) {
        const ManifestFrame* mf = manifest.find_frame(f.frame);
        const std::string prefix = "ids/view" + std::to_string(k) + "/" + frame_stem(f.frame) + ".";
        fs::path ids_path;
        for (const auto& [rel, sha] : mf->files_sha256)
          if (rel.rfind(prefix, 0) == 0) ids_path = root / rel;
        if (ids_path.empty()) continue;
        std::vector<uint16_t> ids;
        const ImageSize size = read_ids_png(ids_path, ids);
        ViewMasks& m = view_masks[{f.frame, k}];
        m.width = size.width, m.height = size.height;
        m.counts_by_id = coco_rle_counts_by_label(ids, size.width, size.height);
      }
  const auto masks_of = [&](int frame, int view) -> const ViewMasks* {
    const auto it = view_masks.find({frame, view});
    return it == view_masks.end() ? nullptr : &it->second;
  };
  std::vector<std::pair<fs::path, Json>> files;
  for (const auto& [split, list] : by_split) {
    for (int k = 1; k <= manifest.num_views; ++k)
      files.push_back({"person_keypoints_" + split + "_view" + std::to_string(k) + ".json",
                       coco_keypoints_json(list, k, image_file, masks_of)});
    files.push_back({"person_keypoints_" + split + ".json",
                     coco_keypoints_json(list, 0, image_file, masks_of)});
  }
  ExportSummary summary;
  if (!manifest.has_images)
    summary.warnings.push_back(
        "the dataset has no images (--no-images): images/ is empty, file_name points nowhere, "
        "and without id buffers there are no segmentation masks (area is the box area)");
  prepare_export_dir(root, options);
  fs::create_directories(options.out / "annotations");
  for (const auto& [name, json] : files) {
    write_json_atomic(options.out / "annotations" / name, json);
    ++summary.files;
  }
  for (const auto& f : frames)
    for (int k = 1; k <= manifest.num_views; ++k) {
      const auto src = dataset_image_path(root, manifest, f.frame, "view" + std::to_string(k));
      if (!src) continue;
      link_or_copy_file(*src, options.out / "images" / image_file(f.frame, k), options.link_images);
      ++summary.images;
    }
  summary.frames = static_cast<int>(frames.size());
  return summary;
}

}  // namespace csrd
