#include "generator/export_wildtrack.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <opencv2/core.hpp>

#include "core/dataset_files.h"
#include "core/error.h"
#include "generator/detector_model.h"

namespace csrd {
namespace {
namespace fs = std::filesystem;

std::string padded(int value, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%0*d", digits, value);
  return buf;
}

// Writes an OpenCV FileStorage XML file under a temporary name, then renames it.
void write_filestorage(const fs::path& path,
                       const std::vector<std::pair<std::string, cv::Mat>>& mats) {
  const fs::path tmp = path.string() + ".tmp.xml";  // FileStorage picks the format from the suffix
  {
    cv::FileStorage out(tmp.string(), cv::FileStorage::WRITE);
    if (!out.isOpened()) throw InputError(path.string(), "", "cannot open for writing");
    for (const auto& [name, m] : mats) out << name << m;
  }
  fs::rename(tmp, path);
}

cv::Mat to_cv(const Eigen::MatrixXd& m) {
  cv::Mat out(static_cast<int>(m.rows()), static_cast<int>(m.cols()), CV_64F);
  for (int r = 0; r < m.rows(); ++r)
    for (int c = 0; c < m.cols(); ++c) out.at<double>(r, c) = m(r, c);
  return out;
}

// WILDTRACK boxes are integer pixels with inclusive max corners.
Json view_box_json(int view_num, const Box* box, const PinholeCamera* camera) {
  if (!box) return {{"viewNum", view_num}, {"xmin", -1}, {"ymin", -1}, {"xmax", -1}, {"ymax", -1}};
  const auto clampi = [](double v, int hi) {
    return std::max(0, std::min(hi, static_cast<int>(v)));
  };
  return {{"viewNum", view_num},
          {"xmin", clampi(std::floor((*box)[0]), camera->width - 1)},
          {"ymin", clampi(std::floor((*box)[1]), camera->height - 1)},
          {"xmax", clampi(std::ceil((*box)[2]) - 1, camera->width - 1)},
          {"ymax", clampi(std::ceil((*box)[3]) - 1, camera->height - 1)}};
}
}  // namespace

int PositionGrid::position_id(const Vec2& world) const {
  const int gx =
      std::clamp(static_cast<int>(std::floor((world.x() - origin_x_m) / cell_m)), 0, width - 1);
  const int gy =
      std::clamp(static_cast<int>(std::floor((world.y() - origin_y_m) / cell_m)), 0, height - 1);
  return gx + gy * width;
}

Vec2 PositionGrid::cell_corner_world(int id) const {
  return Vec2(origin_x_m + (id % width) * cell_m, origin_y_m + (id / width) * cell_m);
}

Vec2 PositionGrid::cell_centre_world(int id) const {
  return cell_corner_world(id) + Vec2(0.5, 0.5) * cell_m;
}

PositionGrid position_grid_for_area(double size_x_m, double size_y_m) {
  PositionGrid g;
  g.origin_x_m = -size_x_m / 2.0;
  g.origin_y_m = -size_y_m / 2.0;
  g.width = static_cast<int>(std::ceil(size_x_m / g.cell_m - 1e-9));
  g.height = static_cast<int>(std::ceil(size_y_m / g.cell_m - 1e-9));
  return g;
}

void wildtrack_extrinsics(const PinholeCamera& camera, const PositionGrid& grid, Vec3& rvec,
                          Vec3& tvec) {
  // cam_from_grid = cam_from_world * world_from_grid, world_from_grid = translation(origin).
  const Mat3 R = camera.cam_from_world.linear();
  tvec = camera.cam_from_world.translation() + R * Vec3(grid.origin_x_m, grid.origin_y_m, 0.0);
  const Eigen::AngleAxisd aa(R);
  rvec = aa.axis() * aa.angle();
}

ExportSummary export_wildtrack(const fs::path& root, const ExportOptions& options) {
  const DatasetManifest manifest = read_dataset_manifest(root);
  const std::vector<FrameAnnotation> frames = read_dataset_frames(root, manifest, options.split);
  const JsonView config(manifest.config, (root / "dataset.json").string(), "/config");
  const PositionGrid grid = position_grid_for_area(config.at("area").at("size_x_m").as_number(),
                                                   config.at("area").at("size_y_m").as_number());
  ExportSummary summary;
  std::vector<std::pair<fs::path, Json>> positions;
  for (const auto& f : frames) {
    Json people = Json::array();
    for (const auto& s : f.subjects) {
      Json views = Json::array();
      for (int k = 1; k <= manifest.num_views; ++k) {
        const CameraAnnotation* cam = f.find_camera(k);
        const ViewAnnotation* va = nullptr;
        for (const auto& v : f.views)
          if (v.view == k) va = &v;
        const ViewSubjectAnnotation* a = nullptr;
        if (va)
          for (const auto& x : va->annotations)
            if (x.id == s.id) a = &x;
        // The whole body's box in the image, as WILDTRACK annotates people (occluded parts too).
        Box b;
        bool has = false;
        if (a && cam) {
          b = {std::max(0.0, a->bbox_full[0]), std::max(0.0, a->bbox_full[1]),
               std::min<double>(cam->camera.width, a->bbox_full[2]),
               std::min<double>(cam->camera.height, a->bbox_full[3])};
          has = b[2] > b[0] && b[3] > b[1];
        }
        views.push_back(view_box_json(k - 1, has ? &b : nullptr, cam ? &cam->camera : nullptr));
      }
      people.push_back(
          {{"personID", s.id}, {"positionID", grid.position_id(s.position)}, {"views", views}});
    }
    positions.push_back({padded(f.frame, 5) + ".json", people});
  }
  // Calibration: the cameras move every frame (worn on heads), so one file per camera
  // holds the first exported frame's pose; csrd_grid.json lists every frame's extrinsics.
  if (frames.empty()) throw InputError(root.string(), "--split", "no frames to export");
  Json per_frame = Json::object();
  int moved = 0;  // frames whose cameras differ from the first frame's
  for (const auto& f : frames) {
    Json cams = Json::object();
    bool differs = false;
    for (const auto& c : f.cameras) {
      Vec3 rvec, tvec;
      wildtrack_extrinsics(c.camera, grid, rvec, tvec);
      cams["Camera" + std::to_string(c.view)] = {{"rvec", {rvec.x(), rvec.y(), rvec.z()}},
                                                 {"tvec", {tvec.x(), tvec.y(), tvec.z()}}};
      const CameraAnnotation* first = frames.front().find_camera(c.view);
      differs |= !first || !first->camera.cam_from_world.isApprox(c.camera.cam_from_world, 1e-12);
    }
    moved += differs;
    per_frame[std::to_string(f.frame)] = cams;
  }
  const bool moving = moved > 0;
  if (moving)
    summary.warnings.push_back(
        "the cameras move (head-worn): " + std::to_string(moved) + " of " +
        std::to_string(frames.size()) + " frames have other poses than frame " +
        std::to_string(frames.front().frame) +
        ", whose calibration calibrations/ holds; calibrations/per_frame/ and csrd_grid.json "
        "hold every frame's. MVDet-style loaders read one calibration per camera: generate with "
        "--set camera.static=true --set city.layouts=1 for cameras that stay put");

  prepare_export_dir(root, options);
  fs::create_directories(options.out / "annotations_positions");
  for (const auto& [name, json] : positions) {
    write_json_atomic(options.out / "annotations_positions" / name, json);
    ++summary.files;
  }
  const auto write_calibration = [&](const FrameAnnotation& f, const fs::path& intr_dir,
                                     const fs::path& extr_dir) {
    fs::create_directories(intr_dir);
    fs::create_directories(extr_dir);
    for (const auto& c : f.cameras) {
      const std::string name = "Camera" + std::to_string(c.view);
      Vec3 rvec, tvec;
      wildtrack_extrinsics(c.camera, grid, rvec, tvec);
      write_filestorage(intr_dir / ("intr_" + name + ".xml"),
                        {{"camera_matrix", to_cv(c.camera.K)},
                         {"distortion_coefficients", cv::Mat::zeros(1, 5, CV_64F)}});
      write_filestorage(extr_dir / ("extr_" + name + ".xml"),
                        {{"rvec", to_cv(rvec)}, {"tvec", to_cv(tvec)}});
      summary.files += 2;
    }
  };
  write_calibration(frames.front(), options.out / "calibrations" / "intrinsic",
                    options.out / "calibrations" / "extrinsic");
  if (moving)
    for (const auto& f : frames) {
      const fs::path dir = options.out / "calibrations" / "per_frame" / padded(f.frame, 5);
      write_calibration(f, dir / "intrinsic", dir / "extrinsic");
    }
  for (const auto& f : frames)
    for (int k = 1; k <= manifest.num_views; ++k) {
      const auto src = dataset_image_path(root, manifest, f.frame, "view" + std::to_string(k));
      if (!src) continue;
      link_or_copy_file(*src,
                        options.out / "Image_subsets" / ("C" + std::to_string(k)) /
                            (padded(f.frame, 4) + src->extension().string()),
                        options.link_images);
      ++summary.images;
    }
  const Json grid_json = {
      {"world_frame",
       "csrd world shifted to the area's min corner: x_export = x + size_x/2, y_export = y + "
       "size_y/2, "
       "z up, meters"},
      {"origin_in_csrd_world_m", {grid.origin_x_m, grid.origin_y_m}},
      {"cell_m", grid.cell_m},
      {"W_grid", grid.width},
      {"H_grid", grid.height},
      {"position_id",
       "gx + gy * W_grid, gx = floor(x_export / cell_m), gy = floor(y_export / cell_m)"},
      {"calibration_frame", frames.front().frame},
      {"extrinsics_per_frame", per_frame}};
  write_json_atomic(options.out / "csrd_grid.json", grid_json);
  ++summary.files;
  summary.frames = static_cast<int>(frames.size());
  return summary;
}

}  // namespace csrd
