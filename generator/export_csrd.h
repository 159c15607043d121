// `csrd export --format csrd`: the layout and conventions of the BEVSee authors'
// loaders (docs/exports.md), plus the options and helpers shared by the
// three exporters (csrd, coco, wildtrack).
//
//   <out>/hor<k>_video/<frame:06d>.<ext>   FPV images of view k (when the dataset has them)
//   <out>/top_video/<frame:06d>.<ext>      top images
//   <out>/annotation/camera<k>.txt         k >= 2: "<frame> x y r" per frame
//   <out>/annotation/{fp,fps,fv,fv_sk_box,f_top_bbox_pid}.json   the dicts, as JSON;
//                                          scripts/csrd_json_to_pth.py writes the .pth
//   <out>/log/                             empty (the authors' code writes there)
//   <out>/csrd_export.json                 what was exported, from which dataset
//
// Poses are in camera 1's ground frame: x = right of camera 1, y = forward of camera 1,
// r = heading in degrees in [0, 360) clockwise from camera 1's forward; x, y in CSRD raw
// units (meters / 0.212; the authors' code multiplies by 0.212).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/annotation.h"
#include "core/dataset_manifest.h"
#include "core/split.h"
#include "core/detections.h"

namespace csrd {

constexpr double kCsrdMetersPerUnit = 0.212;
// The authors' loaders index subject ids 1..20 and colours up to 25.
constexpr int kCsrdMaxSubjectId = 20;

struct CsrdPose {
  double x = 0.0, y = 0.0;  // CSRD raw units
  double r_deg = 0.0;       // [0, 360), clockwise from camera 1's forward
};
// A ground point + heading (world frame) in the authors' camera-1 convention.
CsrdPose csrd_pose_in_camera1(const Pose2& camera1_in_world, const Vec2& position_in_world,
                              double yaw_in_world_deg);

struct ExportOptions {
  std::filesystem::path out;
  Split split;                                      // only these frames; default every frame
  std::optional<std::filesystem::path> detections;  // csrd: fv_sk_box from this file
  bool overwrite = false;   // allow a non-empty out folder (files are replaced)
  bool link_images = true;  // hard-link (else copy) the dataset's images
};

struct ExportSummary {
  int frames = 0;
  int images = 0;  // image files linked or copied
  int files = 0;   // annotation files written
  std::vector<std::string> warnings;
  std::string detections_source;  // csrd: where fv_sk_box came from
};

ExportSummary export_csrd(const std::filesystem::path& dataset, const ExportOptions& options);

// --- helpers shared by the exporters ---

// Refuses an out folder that is, lies inside or holds the dataset or the detections file
// (even with overwrite), and a non-empty one unless overwrite; creates it.
void prepare_export_dir(const std::filesystem::path& dataset, const ExportOptions& options);
// The dataset's image of (frame, folder) where folder is "view<k>" or "top", or nullopt
// when the dataset has no images. Its extension comes from the manifest's file list.
std::optional<std::filesystem::path> dataset_image_path(const std::filesystem::path& root,
                                                        const DatasetManifest& manifest, int frame,
                                                        const std::string& folder);
// Hard link, falling back to a copy (other file system); replaces an existing file.
void link_or_copy_file(const std::filesystem::path& from, const std::filesystem::path& to,
                       bool link);

}  // namespace csrd
