// `csrd export --format wildtrack`: the WILDTRACK / MultiviewX layout that multi-view
// detectors such as MVDet read (docs/exports.md).
//
//   <out>/annotations_positions/<frame:05d>.json   [{personID, positionID, views: [...]}]
//   <out>/calibrations/intrinsic/intr_Camera<k>.xml  camera_matrix, distortion_coefficients
//   <out>/calibrations/extrinsic/extr_Camera<k>.xml  rvec, tvec (Rodrigues, world -> camera)
//   <out>/Image_subsets/C<k>/<frame:04d>.<ext>       linked images (when present)
//   <out>/csrd_grid.json                            the grid and world frame used
//
// World frame of the export ("grid world", as MultiviewX): the csrd world shifted so that
// its origin is the area's min corner (x = -size_x/2, y = -size_y/2), same axes, meters,
// z up. positionID = gx + gy * W_grid with gx = floor(x_grid / 0.025), and the cell's
// world point is (gx * 0.025, gy * 0.025) as MVDet's MultiviewX loader decodes it.
#pragma once

#include <filesystem>

#include "core/annotation.h"
#include "generator/exporter.h"

namespace csrd {

struct PositionGrid {
  double origin_x_m = 0.0, origin_y_m = 0.0;  // csrd world coordinates of the grid origin
  double cell_m = 0.025;
  int width = 0, height = 0;  // cells along x and y

  // The cell of a csrd-world ground point (clamped to the grid).
  int position_id(const Vec2& world) const;
  // The csrd-world point of a cell's corner (MultiviewX decoding) and centre.
  Vec2 cell_corner_world(int position_id) const;
  Vec2 cell_centre_world(int position_id) const;
  // csrd world -> grid world (the export's world frame).
  Vec3 to_grid_world(const Vec3& world) const { return world - Vec3(origin_x_m, origin_y_m, 0.0); }
};
// The grid covering the area |x| <= size_x/2, |y| <= size_y/2 with 2.5 cm cells.
PositionGrid position_grid_for_area(double size_x_m, double size_y_m);

// Rodrigues vector and translation of the grid-world -> camera transform.
void wildtrack_extrinsics(const PinholeCamera& camera, const PositionGrid& grid, Vec3& rvec,
                          Vec3& tvec);

ExportSummary export_wildtrack(const std::filesystem::path& dataset, const ExportOptions& options);

}  // namespace csrd
