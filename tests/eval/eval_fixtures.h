// Test fixtures for the metrics, built in code: frames with cameras and subjects given
// by world ground poses, one detection per visible subject (in the listed order), the
// id sidecar, and the perfect prediction, all as in-memory EvalData or files.
#pragma once

#include <unistd.h>
#include <filesystem>
#include <map>
#include <vector>

#include "core/annotation.h"
#include "core/dataset_manifest.h"
#include "core/detections.h"
#include "core/predictions.h"
#include "eval/evaluation.h"

namespace csrd::testing {

inline const char* kFixtureDatasetId = "fixture-0123456789ab";

struct Cam {
  int view;
  double x, y, yaw_deg;
};
struct Sub {
  int id;
  double x, y, yaw_deg;
};

struct FixtureFrame {
  FrameAnnotation annotation;
  FrameDetections detections;
  FrameDetectionIds ids;
};

inline CameraAnnotation make_camera(const Cam& c) {
  CameraAnnotation a;
  a.view = c.view;
  a.wearer_id = 0;
  a.position = Vec3(c.x, c.y, 1.6);
  a.yaw_deg = c.yaw_deg;
  a.camera.width = 640;
  a.camera.height = 480;
  a.camera.K << 400, 0, 320, 0, 400, 240, 0, 0, 1;
  Rigid3 world_from_cam = Rigid3::Identity();
  world_from_cam.linear() = world_from_cam_rotation(c.yaw_deg, 0.0, 0.0);
  world_from_cam.translation() = a.position;
  a.camera.cam_from_world = world_from_cam.inverse();
  return a;
}

// visible[view] = subject ids detected in that view, in detection order; id 0 makes a
// false detection (sidecar null).
inline FixtureFrame make_frame(int frame, const std::vector<Cam>& cams,
                               const std::vector<Sub>& subs,
                               const std::map<int, std::vector<int>>& visible) {
  FixtureFrame f;
  f.annotation.frame = frame;
  f.detections.frame = frame;
  f.ids.frame = frame;
  for (const Cam& c : cams) f.annotation.cameras.push_back(make_camera(c));
  for (const Sub& s : subs) {
    SubjectAnnotation a;
    a.id = s.id;
    a.identity = 100 + s.id;
    a.position = Vec2(s.x, s.y);
    a.yaw_deg = s.yaw_deg;
    for (auto& j : a.joints_world) j = Vec3(s.x, s.y, 1.0);
    f.annotation.subjects.push_back(a);
  }
  for (const auto& [view, ids] : visible) {
    ViewAnnotation va;
    va.view = view;
    ViewDetections vd;
    vd.view = view;
    std::vector<int>& sidecar = f.ids.ids_by_view[view];
    for (size_t k = 0; k < ids.size(); ++k) {
      const double x1 = 20.0 + 60.0 * k;
      Detection d;
      d.bbox = {x1, 100.0, x1 + 40.0, 300.0, 0.9};
      for (int j = 0; j < kNumCocoJoints; ++j)
        d.keypoints[j] = {x1 + 20.0 + (j % 2 ? 8 : -8), 110.0 + 11.0 * j, 0.8};
      vd.detections.push_back(d);
      sidecar.push_back(ids[k]);
      if (ids[k] > 0) {
        ViewSubjectAnnotation an;
        an.id = ids[k];
        an.bbox_full = {x1, 100.0, x1 + 40.0, 300.0};
        for (int j = 0; j < kNumCocoJoints; ++j)
          an.keypoints[j] = {d.keypoints[j].u, d.keypoints[j].v, kVisible};
        va.annotations.push_back(an);
      }
    }
    f.annotation.views.push_back(va);
    f.detections.views.push_back(vd);
  }
  f.annotation.top.camera = make_camera({0, 0, 0, 0}).camera;
  return f;
}

// Every true subject with a detection, at its true ego pose, detections in view
// order; every non-reference camera at its true ego pose.
inline FramePrediction perfect_prediction(const FixtureFrame& f, int reference_view = 1) {
  const EgoTruth t = ego_truth(f.annotation, reference_view);
  FramePrediction p;
  p.frame = f.annotation.frame;
  p.reference_view = reference_view;
  for (const auto& c : t.cameras)
    p.cameras.push_back({c.view, c.pose.position.x(), c.pose.position.y(), c.pose.yaw_deg});
  for (const auto& s : t.subjects) {
    PredictedSubject ps{s.pose.position.x(), s.pose.position.y(), s.pose.yaw_deg, {}};
    for (const auto& [view, ids] : f.ids.ids_by_view)
      for (size_t k = 0; k < ids.size(); ++k)
        if (ids[k] == s.id) ps.detections.push_back({view, static_cast<int>(k)});
    if (!ps.detections.empty()) p.subjects.push_back(ps);
  }
  return p;
}

inline EvalData make_data(const std::vector<FixtureFrame>& frames, const Predictions& predictions) {
  EvalData d;
  d.manifest.dataset_id = kFixtureDatasetId;
  d.manifest.generator_version = "test";
  d.manifest.preset = "fixture";
  d.manifest.num_views = 0;
  d.manifest.config = Json::object();
  for (const auto& f : frames) {
    d.manifest.frames.push_back({f.annotation.frame, f.annotation.split, {}});
    d.manifest.num_views = std::max<int>(d.manifest.num_views, f.annotation.cameras.size());
    d.annotations[f.annotation.frame] = f.annotation;
    d.detections.frames[f.annotation.frame] = f.detections;
    d.ids.frames[f.annotation.frame] = f.ids;
  }
  for (const auto& f : d.manifest.frames)
    d.manifest.total_frames = std::max(d.manifest.total_frames, f.frame + 1);
  d.predictions = predictions;
  return d;
}

inline Predictions make_predictions(const std::vector<FramePrediction>& frames) {
  Predictions p;
  p.method = "fixture-method";
  p.dataset = kFixtureDatasetId;
  p.frames = frames;
  return p;
}

// A fresh empty folder under the system temp dir.
inline std::filesystem::path temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("csrd_eval_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// The frame annotation as JSON. core's to_json(FrameAnnotation) iterates the items of
// a temporary (core/annotation.cpp, camera_json(...).items()) and crashes in Release
// builds, so the fixtures write the same schema themselves.
inline Json annotation_json(const FrameAnnotation& f) {
  auto camera = [](const PinholeCamera& c) {
    return Json{{"width", c.width},
                {"height", c.height},
                {"K", matrix_to_json(c.K, 1e-12)},
                {"cam_from_world", matrix_to_json(c.cam_from_world.matrix(), 1e-12)}};
  };
  Json cams = Json::array();
  for (const auto& c : f.cameras) {
    Json cj = camera(c.camera);
    cj["view"] = c.view;
    cj["wearer_id"] = c.wearer_id;
    cj["position"] = {c.position.x(), c.position.y(), c.position.z()};
    cj["yaw_deg"] = c.yaw_deg;
    cj["pitch_deg"] = c.pitch_deg;
    cj["roll_deg"] = c.roll_deg;
    cams.push_back(cj);
  }
  Json subs = Json::array();
  for (const auto& s : f.subjects) {
    Json joints = Json::array();
    for (const auto& p : s.joints_world) joints.push_back({p.x(), p.y(), p.z()});
    subs.push_back({{"id", s.id},
                    {"identity", s.identity},
                    {"position", {s.position.x(), s.position.y()}},
                    {"yaw_deg", s.yaw_deg},
                    {"height_m", s.height_m},
                    {"is_camera_wearer", s.is_camera_wearer},
                    {"joints_world", joints}});
  }
  Json views = Json::array();
  for (const auto& v : f.views) {
    Json anns = Json::array();
    for (const auto& a : v.annotations) {
      Json kps = Json::array();
      for (const auto& k : a.keypoints) kps.push_back({k.u, k.v, k.vis});
      anns.push_back({{"id", a.id},
                      {"bbox_full", a.bbox_full},
                      {"bbox_visible", nullptr},
                      {"truncated", a.truncated},
                      {"keypoints", kps}});
    }
    views.push_back({{"view", v.view}, {"annotations", anns}});
  }
  Json top = camera(f.top.camera);
  top["annotations"] = Json::array();
  return {{"frame", f.frame},
          {"split", f.split},
          {"environment", {{"sun_azimuth_deg", 0.0}, {"sun_elevation_deg", 45.0}}},
          {"cameras", cams},
          {"subjects", subs},
          {"views", views},
          {"top", top}};
}

// Writes a dataset folder (dataset.json, frames/), detections.jsonl,
// detections_gt.jsonl and predictions.json; returns the paths.
inline EvalPaths write_fixture(const std::filesystem::path& dir, const EvalData& d) {
  std::filesystem::create_directories(dir / "dataset" / "frames");
  write_json_atomic(dir / "dataset" / "dataset.json", to_json(d.manifest));
  for (const auto& [f, ann] : d.annotations)
    write_json_atomic(frame_annotation_path(dir / "dataset", f), annotation_json(ann));
  write_detections_jsonl(dir / "detections.jsonl", d.detections);
  write_detection_ids_jsonl(dir / "detections_gt.jsonl", d.ids);
  write_predictions(dir / "predictions.json", d.predictions);
  return {dir / "dataset", dir / "detections.jsonl", {}, dir / "predictions.json"};
}

}  // namespace csrd::testing
