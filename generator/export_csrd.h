// `csrd export --format csrd`: the layout and conventions of the BEVSee authors'
// loaders (docs/exports.md); registered in generator/exporter.cpp.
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
#include "core/detections.h"
#include "core/split.h"
#include "generator/exporter.h"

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

ExportSummary export_csrd(const std::filesystem::path& dataset, const ExportOptions& options);

}  // namespace csrd
