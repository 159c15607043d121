// CSRD/BEVSee export: the authors' camera-1 convention (hand-computed case), and a round
// trip through a small independent reader of the exported files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "core/dataset_files.h"
#include "core/error.h"
#include "core/json_io.h"
#include "generator/detector_model.h"
#include "generator/export_csrd.h"
#include "tests/generator/small_dataset.h"

namespace csrd {
namespace {

namespace fs = std::filesystem;

using csrd::testing::small_dataset;
fs::path fresh_dir(const std::string& name) {
  return csrd::testing::fresh_dir("export_csrd", name);
}

// World pose back from the authors' convention (independent of csrd_pose_in_camera1).
struct WorldPose {
  Vec2 position;
  double yaw_deg;
};
WorldPose from_csrd(const Pose2& cam1, double x, double y, double r) {
  const double a = deg_to_rad(cam1.yaw_deg);
  const Vec2 forward(std::cos(a), std::sin(a)), right(std::sin(a), -std::cos(a));
  return {cam1.position + forward * (y * 0.212) + right * (x * 0.212), cam1.yaw_deg - r};
}

TEST(ExportCsrd, HandComputedCameraToTheRightFacingClockwise) {
  // Camera 1 at the origin facing +x; camera 2 one meter to its right (-y), facing
  // 90 degrees clockwise (world yaw -90).
  const CsrdPose p = csrd_pose_in_camera1(Pose2{Vec2(0, 0), 0.0}, Vec2(0, -1), -90.0);
  EXPECT_NEAR(p.x, 1.0 / 0.212, 1e-12);
  EXPECT_NEAR(p.y, 0.0, 1e-12);
  EXPECT_NEAR(p.r_deg, 90.0, 1e-12);
  // The same relative placement with camera 1 elsewhere, facing 30 degrees.
  const Pose2 cam1{Vec2(2, 3), 30.0};
  const Vec2 right = Vec2(std::cos(deg_to_rad(-60.0)), std::sin(deg_to_rad(-60.0)));
  const CsrdPose q = csrd_pose_in_camera1(cam1, cam1.position + right, 30.0 - 90.0);
  EXPECT_NEAR(q.x, 1.0 / 0.212, 1e-9);
  EXPECT_NEAR(q.y, 0.0, 1e-9);
  EXPECT_NEAR(q.r_deg, 90.0, 1e-9);
  // Two meters ahead, facing back: r = 180; slightly counter-clockwise: r close to 360.
  const CsrdPose ahead = csrd_pose_in_camera1(Pose2{Vec2(0, 0), 0.0}, Vec2(2, 0), 180.0);
  EXPECT_NEAR(ahead.y, 2.0 / 0.212, 1e-12);
  EXPECT_NEAR(ahead.r_deg, 180.0, 1e-12);
  const CsrdPose ccw = csrd_pose_in_camera1(Pose2{Vec2(0, 0), 0.0}, Vec2(0, 1), 10.0);
  EXPECT_NEAR(ccw.x, -1.0 / 0.212, 1e-12);
  EXPECT_NEAR(ccw.r_deg, 350.0, 1e-12);
}

TEST(ExportCsrd, RoundTripGivesTheCanonicalPoses) {
  const fs::path root = small_dataset();
  const fs::path out = fresh_dir("roundtrip");
  ExportOptions options;
  options.out = out;
  const ExportSummary s = export_csrd(root, options);
  const DatasetManifest manifest = read_dataset_manifest(root);
  const auto frames = read_dataset_frames(root, manifest, Split::all());
  EXPECT_EQ(s.frames, static_cast<int>(frames.size()));
  for (int k = 1; k <= manifest.num_views; ++k)
    EXPECT_TRUE(fs::is_directory(out / ("hor" + std::to_string(k) + "_video")));
  EXPECT_TRUE(fs::is_directory(out / "top_video"));
  EXPECT_TRUE(fs::is_directory(out / "log"));
  EXPECT_TRUE(fs::is_empty(out / "log"));

  // camera<k>.txt: "<frame> x y r", one line per frame in frame order.
  for (int k = 2; k <= manifest.num_views; ++k) {
    std::ifstream in(out / "annotation" / ("camera" + std::to_string(k) + ".txt"));
    ASSERT_TRUE(in) << k;
    size_t line_no = 0;
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream ls(line);
      int frame;
      double x, y, r;
      ASSERT_TRUE(ls >> frame >> x >> y >> r) << line;
      ASSERT_LT(line_no, frames.size());
      const FrameAnnotation& f = frames[line_no++];
      EXPECT_EQ(frame, f.frame);
      EXPECT_GE(r, 0.0);
      EXPECT_LT(r, 360.0);
      const CameraAnnotation& cam = *f.find_camera(k);
      const WorldPose w = from_csrd(f.find_camera(1)->ground_pose(), x, y, r);
      EXPECT_NEAR(w.position.x(), cam.position.x(), 1e-6);
      EXPECT_NEAR(w.position.y(), cam.position.y(), 1e-6);
      EXPECT_NEAR(angle_diff_deg(w.yaw_deg, cam.yaw_deg), 0.0, 1e-6);
    }
    EXPECT_EQ(line_no, frames.size());
  }

  // fp / fps: every subject of every frame.
  const Json fp = read_json_file(out / "annotation" / "fp.json");
  const Json fps = read_json_file(out / "annotation" / "fps.json");
  int max_id = 0;
  for (const auto& f : frames) {
    const Pose2 cam1 = f.find_camera(1)->ground_pose();
    ASSERT_TRUE(fps.contains(std::to_string(f.frame)));
    EXPECT_EQ(fps[std::to_string(f.frame)].size(), f.subjects.size());
    for (const auto& subj : f.subjects) {
      max_id = std::max(max_id, subj.id);
      const Json& v = fp.at(std::to_string(f.frame) + "_" + std::to_string(subj.id));
      EXPECT_EQ(v, fps[std::to_string(f.frame)][std::to_string(subj.id)]);
      const WorldPose w =
          from_csrd(cam1, v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
      EXPECT_NEAR(w.position.x(), subj.position.x(), 1e-6);
      EXPECT_NEAR(w.position.y(), subj.position.y(), 1e-6);
      EXPECT_NEAR(angle_diff_deg(w.yaw_deg, subj.yaw_deg), 0.0, 1e-6);
    }
  }
  const bool warned = std::any_of(s.warnings.begin(), s.warnings.end(), [](const std::string& w) {
    return w.find("limit of 20") != std::string::npos;
  });
  EXPECT_EQ(warned, max_id > kCsrdMaxSubjectId);

  // fv: [pid, box] per annotated subject; f_top_bbox_pid: [box, pid].
  const Json fv = read_json_file(out / "annotation" / "fv.json");
  const Json top = read_json_file(out / "annotation" / "f_top_bbox_pid.json");
  for (const auto& f : frames) {
    for (const auto& v : f.views) {
      const Json& list = fv.at(std::to_string(f.frame) + "_" + std::to_string(v.view));
      ASSERT_EQ(list.size(), v.annotations.size());
      for (size_t i = 0; i < list.size(); ++i) {
        EXPECT_EQ(list[i][0].get<int>(), v.annotations[i].id);
        Box b;
        ASSERT_TRUE(detector_visible_box(v.annotations[i], f.find_camera(v.view)->camera, b));
        for (int c = 0; c < 4; ++c) EXPECT_DOUBLE_EQ(list[i][1][c].get<double>(), b[c]);
      }
    }
    const Json& t = top.at(std::to_string(f.frame));
    ASSERT_EQ(t.size(), f.top.annotations.size());
    for (size_t i = 0; i < t.size(); ++i) EXPECT_EQ(t[i][1].get<int>(), f.top.annotations[i].id);
  }
}

// The authors' two-view scripts test on the pair (hor1, hor3): a two-view export holds its
// pair as view 3 too, so they load it unchanged.
TEST(ExportCsrd, TwoViewExportAlsoHoldsItsPairAsView3) {
  ConfigRequest r;
  r.preset = "csrd2";
  r.frames = 4;
  GenerateOptions g;
  g.images = false;
  const fs::path root = csrd::testing::generated_once(resolve_config(r), g, "csrd_export_two_");
  ExportOptions options;
  options.out = fresh_dir("two_view");
  export_csrd(root, options);
  const fs::path ann = options.out / "annotation";
  EXPECT_TRUE(fs::is_directory(options.out / "hor3_video"));
  EXPECT_FALSE(fs::exists(options.out / "hor4_video"));
  EXPECT_EQ(read_file_bytes(ann / "camera3.txt"), read_file_bytes(ann / "camera2.txt"));
  EXPECT_FALSE(read_file_bytes(ann / "camera2.txt").empty());
  const Json fv = read_json_file(ann / "fv.json"), sk = read_json_file(ann / "fv_sk_box.json");
  for (int frame : {0, 1, 2, 3}) {
    const std::string f = std::to_string(frame);
    EXPECT_EQ(fv.at(f + "_3"), fv.at(f + "_2"));
    EXPECT_EQ(sk.at(f + "_3"), sk.at(f + "_2"));
  }
  EXPECT_TRUE(read_json_file(options.out / "csrd_export.json")["view3_is_view2"].get<bool>());
}

TEST(ExportCsrd, FvSkBoxHoldsTheGivenDetections) {
  const fs::path root = small_dataset();
  const DatasetManifest manifest = read_dataset_manifest(root);
  const auto frames = read_dataset_frames(root, manifest, Split::all());
  DetectionSet set;
  const DetectorParams params = detector_params_for_model("hard", "test");
  for (const auto& f : frames)
    set.frames.emplace(f.frame, simulate_frame_detections(f, params, 7).detections);
  const fs::path dir = fresh_dir("dets");
  fs::create_directories(dir);
  write_detections_jsonl(dir / "d.jsonl", set);
  const DetectionSet reread = read_detections(dir / "d.jsonl");

  ExportOptions options;
  options.out = dir / "out";
  options.detections = dir / "d.jsonl";
  export_csrd(root, options);
  const Json sk = read_json_file(options.out / "annotation" / "fv_sk_box.json");
  for (const auto& [frame, fd] : reread.frames)
    for (const auto& v : fd.views) {
      const Json& e = sk.at(std::to_string(frame) + "_" + std::to_string(v.view));
      ASSERT_EQ(e.size(), 2u);
      ASSERT_EQ(e[0].size(), v.detections.size());
      ASSERT_EQ(e[1].size(), v.detections.size());
      for (size_t i = 0; i < v.detections.size(); ++i) {
        ASSERT_EQ(e[0][i].size(), 3u);  // [u[17], v[17], conf[17]]
        ASSERT_EQ(e[1][i].size(), 5u);
        for (int j = 0; j < kNumCocoJoints; ++j) {
          EXPECT_DOUBLE_EQ(e[0][i][0][j].get<double>(), v.detections[i].keypoints[j].u);
          EXPECT_DOUBLE_EQ(e[0][i][1][j].get<double>(), v.detections[i].keypoints[j].v);
          EXPECT_DOUBLE_EQ(e[0][i][2][j].get<double>(), v.detections[i].keypoints[j].conf);
        }
        for (int c = 0; c < 5; ++c)
          EXPECT_DOUBLE_EQ(e[1][i][c].get<double>(), v.detections[i].bbox[c]);
      }
    }
}

TEST(ExportCsrd, BadInputWritesNothing) {
  const fs::path root = small_dataset();
  ExportOptions options;
  options.out = fresh_dir("bad");
  options.detections = options.out.string() + "_missing.jsonl";
  EXPECT_THROW(export_csrd(root, options), InputError);
  EXPECT_FALSE(fs::exists(options.out));
  // A detections file lacking a frame of the dataset.
  const fs::path dir = fresh_dir("partial");
  fs::create_directories(dir);
  write_file_atomic(dir / "d.jsonl", "{\"frame\": 0, \"views\": []}\n");
  options.detections = dir / "d.jsonl";
  options.out = dir / "out";
  EXPECT_THROW(export_csrd(root, options), InputError);
  EXPECT_FALSE(fs::exists(options.out));
  // A non-empty out folder without overwrite.
  options.detections.reset();
  fs::create_directories(options.out);
  write_file_atomic(options.out / "x", "x");
  EXPECT_THROW(export_csrd(root, options), InputError);
  options.overwrite = true;
  EXPECT_NO_THROW(export_csrd(root, options));
}

}  // namespace
}  // namespace csrd
