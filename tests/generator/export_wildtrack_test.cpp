// WILDTRACK/MultiviewX export: positionIDs decode to the BEV positions within one grid
// cell, and the FileStorage calibration re-projects the world joints to the annotated pixels.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <opencv2/core.hpp>

#include "core/dataset_files.h"
#include "core/json_io.h"
#include "generator/detector_model.h"
#include "generator/export_wildtrack.h"
#include "tests/generator/small_dataset.h"

namespace csrd {
namespace {

namespace fs = std::filesystem;

using csrd::testing::small_dataset;
fs::path fresh_dir(const std::string& name) {
  return csrd::testing::fresh_dir("export_wildtrack", name);
}

std::string padded5(int v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%05d", v);
  return buf;
}

// Reads one calibration pair back with OpenCV and projects a world point (export frame).
struct XmlCamera {
  Mat3 K;
  Mat3 R;
  Vec3 t;
  Vec2 project(const Vec3& p) const {
    const Vec3 c = K * (R * p + t);
    return Vec2(c.x() / c.z(), c.y() / c.z());
  }
};
XmlCamera read_xml_camera(const fs::path& intr, const fs::path& extr) {
  cv::FileStorage fi(intr.string(), cv::FileStorage::READ),
      fe(extr.string(), cv::FileStorage::READ);
  EXPECT_TRUE(fi.isOpened()) << intr;
  EXPECT_TRUE(fe.isOpened()) << extr;
  cv::Mat K, dist, rvec, tvec;
  fi["camera_matrix"] >> K;
  fi["distortion_coefficients"] >> dist;
  fe["rvec"] >> rvec;
  fe["tvec"] >> tvec;
  EXPECT_EQ(K.rows, 3);
  EXPECT_EQ(K.cols, 3);
  EXPECT_EQ(dist.rows, 1);
  EXPECT_EQ(dist.cols, 5);
  EXPECT_EQ(cv::countNonZero(dist), 0);
  EXPECT_EQ(rvec.total(), 3u);
  EXPECT_EQ(tvec.total(), 3u);
  XmlCamera c;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) c.K(r, k) = K.at<double>(r, k);
  const Vec3 rv(rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2));
  // Rodrigues: rotation by |rv| about rv / |rv|.
  c.R = rv.norm() > 0 ? Mat3(Eigen::AngleAxisd(rv.norm(), rv.normalized())) : Mat3::Identity();
  c.t = Vec3(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  return c;
}

TEST(ExportWildtrack, GridCoversTheArea) {
  const PositionGrid g = position_grid_for_area(25.0, 25.0);
  EXPECT_EQ(g.width, 1000);
  EXPECT_EQ(g.height, 1000);
  EXPECT_EQ(g.position_id(Vec2(-12.5, -12.5)), 0);
  EXPECT_EQ(g.position_id(Vec2(12.4999, 12.4999)), 1000 * 1000 - 1);
  EXPECT_EQ(g.position_id(Vec2(-12.5 + 0.0375, -12.5 + 0.0125)), 1);
  EXPECT_EQ(g.position_id(Vec2(-12.5 + 0.0125, -12.5 + 0.0375)), 1000);
}

TEST(ExportWildtrack, PositionsAndCalibrationRoundTrip) {
  const fs::path root = small_dataset();
  const fs::path out = fresh_dir("roundtrip");
  ExportOptions options;
  options.out = out;
  export_wildtrack(root, options);
  const DatasetManifest manifest = read_dataset_manifest(root);
  const auto frames = read_dataset_frames(root, manifest, Split::all());
  const Json grid_json = read_json_file(out / "csrd_grid.json");
  const PositionGrid grid = position_grid_for_area(25.0, 25.0);
  EXPECT_EQ(grid_json["W_grid"].get<int>(), grid.width);
  EXPECT_DOUBLE_EQ(grid_json["cell_m"].get<double>(), 0.025);
  const double x0 = grid_json["origin_in_csrd_world_m"][0].get<double>(),
               y0 = grid_json["origin_in_csrd_world_m"][1].get<double>();
  const int W = grid_json["W_grid"].get<int>();
  int checked_joints = 0;
  double worst_px = 0.0;
  for (const auto& f : frames) {
    const Json people =
        read_json_file(out / "annotations_positions" / (padded5(f.frame) + ".json"));
    ASSERT_EQ(people.size(), f.subjects.size());
    for (const auto& p : people) {
      const SubjectAnnotation* s = f.find_subject(p["personID"].get<int>());
      ASSERT_TRUE(s);
      const int pos = p["positionID"].get<int>();
      // MultiviewX decoding: x = pos % W, y = pos / W, times the cell size.
      const double x = x0 + (pos % W) * 0.025, y = y0 + (pos / W) * 0.025;
      EXPECT_GE(s->position.x() - x, -1e-9);
      EXPECT_LT(s->position.x() - x, 0.025 + 1e-9);
      EXPECT_GE(s->position.y() - y, -1e-9);
      EXPECT_LT(s->position.y() - y, 0.025 + 1e-9);
      ASSERT_EQ(p["views"].size(), static_cast<size_t>(manifest.num_views));
      for (int k = 0; k < manifest.num_views; ++k) {
        const Json& v = p["views"][k];
        EXPECT_EQ(v["viewNum"].get<int>(), k);
        bool annotated = false;
        for (const auto& va : f.views)
          if (va.view == k + 1)
            for (const auto& a : va.annotations) annotated |= a.id == s->id;
        if (v["xmin"].get<int>() == -1) {
          EXPECT_EQ(v["xmax"].get<int>(), -1);
        } else {
          EXPECT_TRUE(annotated);
          EXPECT_LE(v["xmin"].get<int>(), v["xmax"].get<int>());
          EXPECT_LE(v["ymin"].get<int>(), v["ymax"].get<int>());
        }
      }
    }
    // Calibration of this frame (per_frame/) and, for the first frame, calibrations/.
    std::vector<fs::path> dirs = {out / "calibrations" / "per_frame" / padded5(f.frame)};
    if (&f == &frames.front()) dirs.push_back(out / "calibrations");
    for (const auto& dir : dirs)
      for (const auto& va : f.views) {
        const std::string name = "Camera" + std::to_string(va.view);
        const XmlCamera cam = read_xml_camera(dir / "intrinsic" / ("intr_" + name + ".xml"),
                                              dir / "extrinsic" / ("extr_" + name + ".xml"));
        for (const auto& a : va.annotations) {
          const SubjectAnnotation* s = f.find_subject(a.id);
          for (int j = 0; j < kNumCocoJoints; ++j) {
            if (a.keypoints[j].vis == kOutsideImage) continue;
            const Vec3 pw = s->joints_world[j] - Vec3(x0, y0, 0.0);
            const Vec2 uv = cam.project(pw);
            const double e = std::hypot(uv.x() - a.keypoints[j].u, uv.y() - a.keypoints[j].v);
            worst_px = std::max(worst_px, e);
            EXPECT_LT(e, 0.01) << "frame " << f.frame << " view " << va.view << " id " << a.id
                               << " joint " << j;
            ++checked_joints;
          }
        }
      }
  }
  EXPECT_GT(checked_joints, 100);
  std::printf("wildtrack re-projection: %d joints, worst %.2e px\n", checked_joints, worst_px);
}

// camera.static: one calibration serves every frame, as MVDet-style loaders assume; the
// export then neither warns nor writes per-frame calibration.
TEST(ExportWildtrack, StaticCamerasNeedOneCalibration) {
  ConfigRequest r;
  r.preset = "csrd5";
  r.frames = 4;
  r.set = {"camera.static=true", "city.layouts=1"};
  GenerateOptions g;
  g.images = false;
  const fs::path root = csrd::testing::generated_once(resolve_config(r), g, "csrd_static_rig_");
  const fs::path out = fresh_dir("static");
  ExportOptions options;
  options.out = out;
  const ExportSummary summary = export_wildtrack(root, options);
  for (const auto& w : summary.warnings) EXPECT_EQ(w.find("cameras move"), std::string::npos) << w;
  EXPECT_FALSE(fs::exists(out / "calibrations" / "per_frame"));
  const Json grid_json = read_json_file(out / "csrd_grid.json");
  const double x0 = grid_json["origin_in_csrd_world_m"][0].get<double>(),
               y0 = grid_json["origin_in_csrd_world_m"][1].get<double>();
  const DatasetManifest manifest = read_dataset_manifest(root);
  int checked = 0;
  for (const auto& f : read_dataset_frames(root, manifest, Split::all()))
    for (const auto& va : f.views) {
      const std::string name = "Camera" + std::to_string(va.view);
      const XmlCamera cam =
          read_xml_camera(out / "calibrations" / "intrinsic" / ("intr_" + name + ".xml"),
                          out / "calibrations" / "extrinsic" / ("extr_" + name + ".xml"));
      for (const auto& a : va.annotations) {
        const SubjectAnnotation* s = f.find_subject(a.id);
        for (int j = 0; j < kNumCocoJoints; ++j) {
          if (a.keypoints[j].vis == kOutsideImage) continue;
          const Vec2 uv = cam.project(s->joints_world[j] - Vec3(x0, y0, 0.0));
          EXPECT_LT(std::hypot(uv.x() - a.keypoints[j].u, uv.y() - a.keypoints[j].v), 0.01)
              << "frame " << f.frame;
          ++checked;
        }
      }
    }
  EXPECT_GT(checked, 100);
  // And the moving default warns.
  ExportOptions moving;
  moving.out = fresh_dir("moving");
  bool warned = false;
  for (const auto& w : export_wildtrack(small_dataset(), moving).warnings)
    warned |= w.find("cameras move") != std::string::npos;
  EXPECT_TRUE(warned);
}

}  // namespace
}  // namespace csrd
