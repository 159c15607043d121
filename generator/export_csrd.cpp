#include "generator/export_csrd.h"

#include <cmath>
#include <cstdio>
#include <map>

#include "core/dataset_files.h"
#include "core/error.h"
#include "core/geometry.h"
#include "core/json_io.h"
#include "core/output_paths.h"
#include "generator/detector_model.h"

namespace csrd {
namespace {

namespace fs = std::filesystem;

Json box_json(const Box& b) { return Json::array({b[0], b[1], b[2], b[3]}); }

Json pose_json(const CsrdPose& p) { return Json::array({p.x, p.y, p.r_deg}); }

// "%.9f" keeps camera<k>.txt far below the 1e-6 m the round trip needs, in any locale-free way.
std::string fixed9(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9f", v);
  return buf;
}

// fv_sk_box value: (keypoints[n][3][17], boxes[n][5]) as the authors' loader expects.
Json sk_box_json(const ViewDetections* view) {
  Json sks = Json::array(), boxes = Json::array();
  if (view) {
    for (const auto& d : view->detections) {
      Json us = Json::array(), vs = Json::array(), cs = Json::array();
      for (const auto& k : d.keypoints) us.push_back(k.u), vs.push_back(k.v), cs.push_back(k.conf);
      sks.push_back(Json::array({us, vs, cs}));
      boxes.push_back(Json::array({d.bbox[0], d.bbox[1], d.bbox[2], d.bbox[3], d.bbox[4]}));
    }
  }
  return Json::array({sks, boxes});
}

}  // namespace

CsrdPose csrd_pose_in_camera1(const Pose2& camera1, const Vec2& position, double yaw_deg) {
  const Vec2 ego = point_in_ego(camera1, position);  // x forward, y left
  CsrdPose p;
  p.x = -ego.y() / kCsrdMetersPerUnit;
  p.y = ego.x() / kCsrdMetersPerUnit;
  double r = -yaw_in_ego_deg(camera1, yaw_deg);  // counter-clockwise -> clockwise
  if (r < 0.0) r += 360.0;
  if (r >= 360.0) r -= 360.0;
  p.r_deg = r;
  return p;
}

ExportSummary export_csrd(const fs::path& root, const ExportOptions& options) {
  // Read and check everything before writing anything.
  const DatasetManifest manifest = read_dataset_manifest(root);
  const std::vector<FrameAnnotation> frames = read_dataset_frames(root, manifest, options.split);
  ExportSummary summary;
  DetectionSet detections;
  if (options.detections) {
    detections = read_detections(*options.detections);
    for (const auto& f : frames)
      if (!detections.find_frame(f.frame))
        throw InputError(options.detections->string(), "frame " + std::to_string(f.frame),
                         "the detections have no entry for this frame of the dataset");
    summary.detections_source = options.detections->string();
  } else {
    // The authors' fv_sk_box came from OpenPifPaf: use the pifpaf model by default.
    const DetectorParams params = detector_params_for_model("pifpaf", "");
    for (const auto& f : frames)
      detections.frames.emplace(f.frame,
                                simulate_frame_detections(f, params, manifest.seed).detections);
    summary.detections_source =
        "csrd detect --model pifpaf --seed " + std::to_string(manifest.seed);
  }

  std::map<int, std::string> camera_lines;  // view k >= 2 -> file text
  Json fp = Json::object(), fps = Json::object(), fv = Json::object(), fv_sk_box = Json::object(),
       top = Json::object();
  int max_id = 0;
  for (const auto& f : frames) {
    const CameraAnnotation* cam1 = f.find_camera(1);
    if (!cam1)
      throw InputError(frame_annotation_path(root, f.frame).string(), "/cameras",
                       "no camera of view 1 (the authors' reference view)");
    const Pose2 ref = cam1->ground_pose();
    const std::string fs_ = std::to_string(f.frame);
    for (const auto& c : f.cameras) {
      if (c.view < 2) continue;
      const CsrdPose p = csrd_pose_in_camera1(ref, c.position.head<2>(), c.yaw_deg);
      camera_lines[c.view] +=
          fs_ + " " + fixed9(p.x) + " " + fixed9(p.y) + " " + fixed9(p.r_deg) + "\n";
    }
    Json frame_pids = Json::object();
    for (const auto& s : f.subjects) {
      const Json pose = pose_json(csrd_pose_in_camera1(ref, s.position, s.yaw_deg));
      fp[fs_ + "_" + std::to_string(s.id)] = pose;
      frame_pids[std::to_string(s.id)] = pose;
      max_id = std::max(max_id, s.id);
    }
    fps[fs_] = frame_pids;
    const FrameDetections* fd = detections.find_frame(f.frame);
    for (const auto& v : f.views) {
      const PinholeCamera& camera = f.find_camera(v.view)->camera;
      Json list = Json::array();
      for (const auto& a : v.annotations) {
        Box b;
        if (detector_visible_box(a, camera, b)) list.push_back(Json::array({a.id, box_json(b)}));
      }
      const std::string key = fs_ + "_" + std::to_string(v.view);
      fv[key] = list;
      fv_sk_box[key] = sk_box_json(fd ? fd->find_view(v.view) : nullptr);
    }
    Json tops = Json::array();
    for (const auto& t : f.top.annotations) tops.push_back(Json::array({box_json(t.bbox), t.id}));
    top[fs_] = tops;
  }
  // The authors' two-view scripts (view_num = 2) train on the pair (hor1, hor2) and test on
  // (hor1, hor3), the layout of their five-view folder. A two-view export therefore also
  // holds its pair as view 3: hor3_video = hor2_video's images, camera3.txt = camera2.txt,
  // and the "<frame>_3" keys of fv and fv_sk_box = the "<frame>_2" ones.
  const bool alias_pair = manifest.num_views == 2;
  if (alias_pair) {
    camera_lines[3] = camera_lines[2];
    for (const auto& f : frames) {
      const std::string two = std::to_string(f.frame) + "_2",
                        three = std::to_string(f.frame) + "_3";
      if (fv.contains(two)) fv[three] = fv[two];
      if (fv_sk_box.contains(two)) fv_sk_box[three] = fv_sk_box[two];
    }
  }
  if (max_id > kCsrdMaxSubjectId)
    summary.warnings.push_back("subject ids go up to " + std::to_string(max_id) +
                               ", beyond the authors' limit of " +
                               std::to_string(kCsrdMaxSubjectId) +
                               " (their loaders index ids 1..20 and colours up to 25); lower "
                               "people.walkers_max or remap ids before using their code");
  if (manifest.num_views > 9)
    summary.warnings.push_back(
        "more than 9 views: the authors' loaders read the view from one digit of hor<k>_video");
  if (!manifest.has_images)
    summary.warnings.push_back(
        "the dataset has no images (--no-images): hor<k>_video/ and top_video/ are empty");

  prepare_export_dir(root, options);
  const fs::path ann = options.out / "annotation";
  fs::create_directories(ann);
  fs::create_directories(options.out / "log");
  for (const auto& [view, text] : camera_lines) {
    write_file_atomic(ann / ("camera" + std::to_string(view) + ".txt"), text);
    ++summary.files;
  }
  const std::pair<const char*, const Json*> dicts[] = {
      {"fp", &fp}, {"fps", &fps}, {"fv", &fv}, {"fv_sk_box", &fv_sk_box}, {"f_top_bbox_pid", &top}};
  for (const auto& [name, json] : dicts) {
    write_json_atomic(ann / (std::string(name) + ".json"), *json);
    ++summary.files;
  }
  const int folders = alias_pair ? 3 : manifest.num_views;
  for (int k = 1; k <= folders; ++k)
    fs::create_directories(options.out / ("hor" + std::to_string(k) + "_video"));
  fs::create_directories(options.out / "top_video");
  for (const auto& f : frames) {
    for (int k = 0; k <= manifest.num_views; ++k) {
      const std::string folder = k == 0 ? "top" : "view" + std::to_string(k);
      const auto src = dataset_image_path(root, manifest, f.frame, folder);
      if (!src) continue;
      const std::string dir = k == 0 ? "top_video" : "hor" + std::to_string(k) + "_video";
      // The authors' loaders sort file names and parse int(name): zero-padded frame numbers.
      link_or_copy_file(*src, options.out / dir / (frame_stem(f.frame) + src->extension().string()),
                        options.link_images);
      ++summary.images;
      if (alias_pair && k == 2)
        link_or_copy_file(
            *src, options.out / "hor3_video" / (frame_stem(f.frame) + src->extension().string()),
            options.link_images);
    }
  }
  Json info = {{"format", "csrd"},
               {"dataset", fs::absolute(root).lexically_normal().string()},
               {"dataset_id", manifest.dataset_id},
               {"views", manifest.num_views},
               {"frames", static_cast<int>(frames.size())},
               {"split", options.split.name()},
               {"meters_per_unit", kCsrdMetersPerUnit},
               {"fv_sk_box_from", summary.detections_source},
               {"view3_is_view2", alias_pair},
               {"pth", "python3 scripts/csrd_json_to_pth.py <out>/annotation"},
               {"warnings", summary.warnings}};
  write_json_atomic(options.out / "csrd_export.json", info);
  summary.frames = static_cast<int>(frames.size());
  return summary;
}

}  // namespace csrd
