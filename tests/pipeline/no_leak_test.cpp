// No ground truth leaks into the methods: permuting the id sidecar and changing the true
// intrinsics, poses and ids in the annotations leaves every non-oracle method's
// predictions byte-identical, while the oracle (which reads the sidecar) changes.
#include <gtest/gtest.h>

#include "core/annotation.h"
#include "core/dataset_manifest.h"
#include "core/detections.h"
#include "core/error.h"
#include "core/geometry.h"
#include "core/json_io.h"
#include "pipeline/methods.h"
#include "pipeline/pipeline.h"

namespace csrd {
namespace {

namespace fs = std::filesystem;
constexpr int kW = 160, kH = 120;

struct Fixture {
  fs::path root;
  fs::path dets;
};

FrameAnnotation annotation(int frame, double focal_scale, double yaw_offset, int id_shift) {
  FrameAnnotation a;
  a.frame = frame;
  for (int v = 1; v <= 2; ++v) {
    CameraAnnotation c;
    c.view = v;
    c.wearer_id = 100 + v + id_shift;
    c.camera.width = kW;
    c.camera.height = kH;
    c.camera.K << 120 * focal_scale, 0, 80, 0, 120 * focal_scale, 60, 0, 0, 1;
    c.position = Vec3(v * 3.0, -v + yaw_offset, 1.6);
    c.yaw_deg = 40.0 * v + yaw_offset;
    a.cameras.push_back(c);
  }
  // A valid top view: oracle-cameras reads the annotations through the dataset reader.
  a.top.camera.width = kW;
  a.top.camera.height = kH;
  a.top.camera.K << 100, 0, 80, 0, 100, 60, 0, 0, 1;
  for (int i = 0; i < 4; ++i) {
    SubjectAnnotation s;
    s.id = 1 + i + id_shift;
    s.position = Vec2(i + yaw_offset, 2.0 * i);
    s.yaw_deg = 10.0 * i + yaw_offset;
    for (auto& j : s.joints_world) j = Vec3(s.position.x(), s.position.y(), 1.0);
    a.subjects.push_back(s);
  }
  return a;
}

void write_annotations(const Fixture& f, double focal_scale, double yaw_offset, int id_shift) {
  for (int frame = 1; frame <= 3; ++frame)
    write_json_atomic(frame_annotation_path(f.root, frame),
                      to_json(annotation(frame, focal_scale, yaw_offset, id_shift)));
}

Fixture make_fixture() {
  Fixture f;
  // One folder per test: ctest runs the tests of this file in parallel.
  f.root =
      fs::temp_directory_path() / (std::string("csrd_no_leak_test_") +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::remove_all(f.root);
  fs::create_directories(f.root / "frames");
  DatasetManifest m;
  m.dataset_id = "csrd2-000000000000";
  m.generator_version = "test";
  m.preset = "csrd2";
  m.num_views = 2;
  m.has_images = true;
  m.total_frames = 4;  // frames 1..3 of 0..3
  m.config = {{"image", {{"width", kW}, {"height", kH}}}};
  DetectionSet dets;
  DetectionIdSet ids;
  Rng rng(11);
  for (int frame = 1; frame <= 3; ++frame) {
    ManifestFrame mf;
    mf.frame = frame;
    FrameDetections fd;
    fd.frame = frame;
    FrameDetectionIds fi;
    fi.frame = frame;
    for (int v = 1; v <= 2; ++v) {
      const std::string rel = "images/view" + std::to_string(v) + "/" + frame_stem(frame) + ".png";
      mf.files_sha256[rel] = "0";
      fs::create_directories((f.root / rel).parent_path());
      BgrImage img;
      img.width = kW;
      img.height = kH;
      img.bgr.assign(kW * kH * 3, 90);
      ViewDetections vd;
      vd.view = v;
      for (int i = 0; i < 4; ++i) {
        Detection d;
        const double x = 15 + 35 * i + rng.uniform(-3, 3), h = 40 + rng.uniform(0, 30);
        d.bbox = {x, 100 - h, x + 0.4 * h, 100, 0.9};
        for (int j = 0; j < kNumCocoJoints; ++j)
          d.keypoints[j] = {x + 0.2 * h + rng.uniform(-3, 3), 100 - h + h * j / 17.0,
                            j == 9 ? 0.0 : 0.8};
        // Person i wears colour i in both views.
        for (int yy = static_cast<int>(d.bbox[1]); yy < 100; ++yy)
          for (int xx = static_cast<int>(x); xx < static_cast<int>(d.bbox[2]) && xx < kW; ++xx) {
            unsigned char* p = &img.bgr[(yy * kW + xx) * 3];
            p[0] = 60 * i, p[1] = 200 - 40 * i, p[2] = 30 + 50 * i;
          }
        vd.detections.push_back(d);
        fi.ids_by_view[v].push_back(1 + i);
      }
      write_bgr_image(f.root / rel, img);
      fd.views.push_back(vd);
    }
    m.frames.push_back(mf);
    dets.frames[frame] = fd;
    ids.frames[frame] = fi;
  }
  write_json_atomic(f.root / "dataset.json", to_json(m));
  f.dets = f.root / "detections.jsonl";
  write_detections_jsonl(f.dets, dets);
  write_detection_ids_jsonl(default_detection_ids_path(f.dets), ids);
  write_annotations(f, 1.0, 0.0, 0);
  // A small untrained LocoNet and tuned parameters with self-supervised weights.
  MlpConfig c;
  c.hidden = 16;
  LocoNet(c, 5).save(f.root / "loconet.bin");
  TunedParams t;
  t.min_similarity = 0.3;
  t.selfsup_weights = VecX::LinSpaced(kAppearanceDims, 0.5, 1.5);
  // Any fixed metric will do: the test is about what the methods read, not its quality.
  t.reid_metric.part_mean = VecX::Constant(kAppearanceDims, 0.1);
  t.reid_metric.projection = MatX::Identity(kAppearanceDims, 8);
  t.reid_metric.weights = VecX::LinSpaced(8, 1.0, 8.0);
  t.reid_metric.bias = 1.0;
  t.reid_metric.scale = 2.0;
  t.reid_min_similarity = 0.2;
  // The shipped re-id and facing networks, beside the parameters that name them.
  for (const std::filesystem::path& net :
       {default_reid_network_path("csrd2"), default_facing_network_path("csrd2")}) {
    std::filesystem::copy_file(net, f.root / net.filename());
    std::filesystem::copy_file(
        std::filesystem::path(net).replace_extension(".json"),
        f.root / std::filesystem::path(net.filename()).replace_extension(".json"));
  }
  t.reid_network = std::make_shared<const ReidNetwork>(
      ReidNetwork::load(f.root / default_reid_network_path("csrd2").filename()));
  t.facing_network = std::make_shared<const FacingNetwork>(
      FacingNetwork::load(f.root / default_facing_network_path("csrd2").filename()));
  t.cnn_selfsup_weights = VecX::LinSpaced(t.reid_network->dims(), 0.5, 1.5);
  write_tuned_params(f.root / "params.json", t, Json::object());
  return f;
}

Predictions predictions_of(const Fixture& f, const std::string& method) {
  RegisterRequest r;
  r.dataset = f.root;
  r.detections = f.dets;
  r.methods = {method};
  r.split = Split::all();
  r.loconet = f.root / "loconet.bin";
  r.params = f.root / "params.json";
  return register_dataset(r).front();
}

std::string run(const Fixture& f, const std::string& method) {
  return dump_json(to_json(predictions_of(f, method)));
}

// oracle-cameras' cameras are the annotated ones, in the reference view's ego frame.
TEST(NoLeak, OracleCamerasPredictsTheAnnotatedCameras) {
  const Fixture f = make_fixture();
  const Predictions p = predictions_of(f, "oracle-cameras");
  ASSERT_EQ(p.frames.size(), 3u);
  const FrameAnnotation a = annotation(1, 1.0, 0.0, 0);
  const Pose2 truth = pose_in_ego(a.cameras[0].ground_pose(), a.cameras[1].ground_pose());
  for (const FramePrediction& fp : p.frames) {
    ASSERT_EQ(fp.cameras.size(), 1u);
    EXPECT_EQ(fp.cameras[0].view, 2);
    EXPECT_NEAR(fp.cameras[0].x, truth.position.x(), 1e-4);
    EXPECT_NEAR(fp.cameras[0].y, truth.position.y(), 1e-4);
    EXPECT_NEAR(fp.cameras[0].yaw_deg, truth.yaw_deg, 1e-3);
  }
  fs::remove_all(f.root);
}

// SAM on exact points with the true association is exact: oracle-vtm-ids predicts the
// annotated camera and the annotated subjects, all in the reference view's ego frame. A
// wrong ego transform of the subjects, or a wrong pose from a matched pair, breaks it.
TEST(NoLeak, OracleVtmWithTrueIdsPredictsTheAnnotatedCamerasAndSubjects) {
  const Fixture f = make_fixture();
  const Predictions p = predictions_of(f, "oracle-vtm-ids");
  ASSERT_EQ(p.frames.size(), 3u);
  const FrameAnnotation a = annotation(1, 1.0, 0.0, 0);
  const Pose2 ego = a.cameras[0].ground_pose();
  const Pose2 truth = pose_in_ego(ego, a.cameras[1].ground_pose());
  for (const FramePrediction& fp : p.frames) {
    ASSERT_EQ(fp.cameras.size(), 1u);
    EXPECT_NEAR(fp.cameras[0].x, truth.position.x(), 1e-3);
    EXPECT_NEAR(fp.cameras[0].y, truth.position.y(), 1e-3);
    EXPECT_NEAR(fp.cameras[0].yaw_deg, truth.yaw_deg, 1e-2);
    ASSERT_EQ(fp.subjects.size(), a.subjects.size());
    for (const PredictedSubject& ps : fp.subjects) {
      ASSERT_EQ(ps.detections.size(), 2u);  // one detection per view, both of one person
      const SubjectAnnotation& s = a.subjects.at(ps.detections[0].index);
      const Vec2 q = point_in_ego(ego, s.position);
      EXPECT_NEAR(ps.x, q.x(), 1e-3);
      EXPECT_NEAR(ps.y, q.y(), 1e-3);
      EXPECT_NEAR(angle_diff_deg(ps.yaw_deg, yaw_in_ego_deg(ego, s.yaw_deg)), 0.0, 1e-2);
    }
  }
  fs::remove_all(f.root);
}

// A method alone computes only the features it reads (no histograms for the network
// methods), yet predicts byte for byte what it predicts among all the methods, whose
// features are computed once for all of them.
TEST(NoLeak, EachMethodAlonePredictsWhatItPredictsAmongAll) {
  const Fixture f = make_fixture();
  RegisterRequest r;
  r.dataset = f.root;
  r.detections = f.dets;
  r.methods = method_names();
  r.split = Split::all();
  r.loconet = f.root / "loconet.bin";
  r.params = f.root / "params.json";
  const std::vector<Predictions> all = register_dataset(r);
  ASSERT_EQ(all.size(), method_names().size());
  for (size_t m = 0; m < all.size(); ++m)
    EXPECT_EQ(run(f, method_names()[m]), dump_json(to_json(all[m]))) << method_names()[m];
  fs::remove_all(f.root);
}

TEST(NoLeak, GroundTruthChangesLeaveNonOraclePredictionsIdentical) {
  const Fixture f = make_fixture();
  std::map<std::string, std::string> before;
  for (const auto& m : method_names()) before[m] = run(f, m);
  // Change the truth: intrinsics, poses, ids in the annotations ...
  write_annotations(f, 1.7, 25.0, 40);
  // ... and permute the sidecar ids (view 2 inconsistently with view 1).
  DetectionIdSet ids = read_detection_ids(default_detection_ids_path(f.dets));
  for (auto& [frame, fi] : ids.frames)
    std::reverse(fi.ids_by_view[2].begin(), fi.ids_by_view[2].end());
  write_detection_ids_jsonl(default_detection_ids_path(f.dets), ids);
  for (const auto& m : method_names()) {
    const std::string after = run(f, m);
    if (m.rfind("oracle-", 0) == 0)
      EXPECT_NE(after, before[m]) << m << " reads ground truth, so the test can fail";
    else
      EXPECT_EQ(after, before[m]) << m;
  }
  // Deleting the annotations entirely changes nothing either (only oracle-cameras reads
  // them, and it names the missing file).
  fs::remove_all(f.root / "frames");
  EXPECT_EQ(run(f, "csrd-consensus"), before["csrd-consensus"]);
  EXPECT_THROW(run(f, "oracle-cameras"), InputError);
  EXPECT_THROW(run(f, "oracle-vtm"), InputError);
  fs::remove_all(f.root);
}

}  // namespace
}  // namespace csrd
