#include "generator/detections_import.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "core/assignment.h"
#include "core/error.h"

namespace csrd {
namespace {

std::array<DetectedKeypoint, kNumCocoJoints> parse_keypoints(const JsonView& kps) {
  std::array<DetectedKeypoint, kNumCocoJoints> out{};
  const bool nested = kps.size() == kNumCocoJoints;   // [[x, y, c]] * 17
  if (!nested) kps.expect_array(3 * kNumCocoJoints);  // OpenPifPaf: flat [x, y, c] * 17
  for (int j = 0; j < kNumCocoJoints; ++j) {
    double x, y, c;
    if (nested) {
      const JsonView k = kps.at(j);
      k.expect_array(3);
      x = k.at(0).as_number(), y = k.at(1).as_number(), c = k.at(2).as_number();
    } else {
      x = kps.at(3 * j).as_number(), y = kps.at(3 * j + 1).as_number(),
      c = kps.at(3 * j + 2).as_number();
    }
    if (c < 0.0 || c > 1.0) kps.fail("keypoint confidences must be in [0, 1]");
    out[j] = c > 0.0 ? DetectedKeypoint{x, y, c} : DetectedKeypoint{0.0, 0.0, 0.0};
  }
  return out;
}

Detection parse_prediction(const JsonView& pj, const PinholeCamera& camera) {
  pj.expect_object();
  Detection d;
  d.keypoints = parse_keypoints(pj.at("keypoints"));
  double score = 0.0;
  if (pj.has("score")) {
    score = pj.at("score").as_number();
    if (score < 0.0 || score > 1.0) pj.at("score").fail("score must be in [0, 1]");
  } else {  // mean joint confidence
    for (const auto& k : d.keypoints) score += k.conf / kNumCocoJoints;
  }
  Box box;
  if (pj.has("bbox")) {
    const JsonView b = pj.at("bbox");
    b.expect_array(4);
    const double x = b.at(0).as_number(), y = b.at(1).as_number(), w = b.at(2).as_number(),
                 h = b.at(3).as_number();
    if (w < 0.0 || h < 0.0) b.fail("bbox is [x, y, w, h] with w, h >= 0");
    box = {x, y, x + w, y + h};
    if (!std::isfinite(box[2]) || !std::isfinite(box[3])) b.fail("bbox corners overflow");
  } else {
    double x1 = 1e300, y1 = 1e300, x2 = -1e300, y2 = -1e300;
    for (const auto& k : d.keypoints) {
      if (k.conf <= 0.0) continue;
      x1 = std::min(x1, k.u), y1 = std::min(y1, k.v), x2 = std::max(x2, k.u),
      y2 = std::max(y2, k.v);
    }
    if (x1 > x2)
      pj.fail("a prediction without \"bbox\" needs at least one keypoint with confidence > 0");
    const double m = 0.1 * std::max(x2 - x1, y2 - y1);
    box = {x1 - m, y1 - m, x2 + m, y2 + m};
  }
  (void)camera;
  d.bbox = {box[0], box[1], box[2], box[3], score};
  return d;
}

// Ground-truth classification of a person no detection matched.
MissReason unmatched_reason(const ViewSubjectAnnotation& a, const PinholeCamera& camera) {
  const DetectorParams defaults;
  Box box;
  if (!detector_visible_box(a, camera, box) || box[3] - box[1] < defaults.min_box_height_px)
    return MissReason::kTooSmall;
  if (a.visible_fraction && *a.visible_fraction < defaults.min_visible_fraction)
    return MissReason::kTooOccluded;
  int visible = 0;
  for (const auto& k : a.keypoints) visible += k.vis == kVisible;
  if (visible < defaults.min_visible_joints) return MissReason::kTooFewJoints;
  return MissReason::kNotMatched;
}

}  // namespace

double box_iou(const Box& a, const Box& b) {
  const double iw = std::min(a[2], b[2]) - std::max(a[0], b[0]);
  const double ih = std::min(a[3], b[3]) - std::max(a[1], b[1]);
  if (iw <= 0.0 || ih <= 0.0) return 0.0;
  const double inter = iw * ih;
  const double uni = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter;
  return uni > 0.0 ? inter / uni : 0.0;
}

std::vector<int> match_detection_ids(const std::vector<Detection>& detections,
                                     const ViewAnnotation& view, const PinholeCamera& camera,
                                     double min_iou) {
  std::vector<int> ids(detections.size(), 0);
  std::vector<Box> gt_boxes;
  std::vector<int> gt_ids;
  for (const auto& a : view.annotations) {
    Box b;
    if (detector_visible_box(a, camera, b)) gt_boxes.push_back(b), gt_ids.push_back(a.id);
  }
  if (detections.empty() || gt_boxes.empty()) return ids;
  // cost = 1 - IoU for admissible pairs and 1 (= leaving both unmatched) otherwise, so
  // the minimum-cost assignment maximises the summed IoU of admissible pairs.
  std::vector<std::vector<double>> cost(detections.size(),
                                        std::vector<double>(gt_boxes.size(), 1.0));
  std::vector<std::vector<double>> iou(detections.size(),
                                       std::vector<double>(gt_boxes.size(), 0.0));
  for (size_t i = 0; i < detections.size(); ++i) {
    const Box db = {detections[i].bbox[0], detections[i].bbox[1], detections[i].bbox[2],
                    detections[i].bbox[3]};
    for (size_t j = 0; j < gt_boxes.size(); ++j) {
      iou[i][j] = box_iou(db, gt_boxes[j]);
      if (iou[i][j] >= min_iou) cost[i][j] = 1.0 - iou[i][j];
    }
  }
  std::vector<double> flat;
  for (const auto& row : cost) flat.insert(flat.end(), row.begin(), row.end());
  const std::vector<int> assignment = min_cost_assignment(flat, static_cast<int>(detections.size()),
                                                          static_cast<int>(gt_boxes.size()));
  for (size_t i = 0; i < detections.size(); ++i)
    if (assignment[i] >= 0 && iou[i][assignment[i]] >= min_iou) ids[i] = gt_ids[assignment[i]];
  return ids;
}

ImportResult import_detections(const std::filesystem::path& file,
                               const std::vector<FrameAnnotation>& frames, double min_iou) {
  return import_detections_json(read_json_file(file), file.string(), file.parent_path(), frames,
                                min_iou);
}

ImportResult import_detections_json(const Json& json, const std::string& file,
                                    const std::filesystem::path& base_dir,
                                    const std::vector<FrameAnnotation>& frames, double min_iou) {
  std::map<int, const FrameAnnotation*> by_frame;
  for (const auto& f : frames) by_frame[f.frame] = &f;
  const JsonView root(json, file);
  root.expect_object();
  const JsonView images = root.at("images");
  ImportResult result;
  std::set<std::pair<int, int>> seen;
  std::map<int, std::map<int, std::vector<Detection>>> parsed;  // frame -> view -> detections
  for (size_t i = 0; i < images.size(); ++i) {
    const JsonView ij = images.at(i);
    ij.expect_object();
    const int frame = ij.at("frame").as_int(), view = ij.at("view").as_int();
    auto fit = by_frame.find(frame);
    if (fit == by_frame.end())
      ij.at("frame").fail("frame " + std::to_string(frame) + " is not in the dataset");
    const CameraAnnotation* cam = fit->second->find_camera(view);
    if (!cam) ij.at("view").fail("view " + std::to_string(view) + " is not in the dataset");
    if (!seen.insert({frame, view}).second)
      ij.fail("frame " + std::to_string(frame) + " view " + std::to_string(view) + " listed twice");
    std::vector<Detection>& out = parsed[frame][view];
    if (ij.has("predictions") == ij.has("file"))
      ij.fail("an image entry needs exactly one of \"predictions\" and \"file\"");
    if (ij.has("predictions")) {
      const JsonView preds = ij.at("predictions");
      for (size_t k = 0; k < preds.size(); ++k)
        out.push_back(parse_prediction(preds.at(k), cam->camera));
    } else {
      const std::filesystem::path pred_path = base_dir / ij.at("file").as_string();
      const Json pred_json = read_json_file(pred_path);
      const JsonView preds(pred_json, pred_path.string());
      for (size_t k = 0; k < preds.size(); ++k)
        out.push_back(parse_prediction(preds.at(k), cam->camera));
    }
    ++result.images;
  }
  for (const auto& [frame, views] : parsed) {
    const FrameAnnotation& fa = *by_frame.at(frame);
    FrameDetectionResult r;
    r.detections.frame = r.ids.frame = frame;
    for (const auto& va : fa.views) {
      const PinholeCamera& camera = fa.find_camera(va.view)->camera;
      ViewDetections vd;
      vd.view = va.view;
      auto it = views.find(va.view);
      if (it != views.end()) vd.detections = it->second;
      // Detectors list their output by decreasing score; keep the file's order otherwise.
      std::stable_sort(
          vd.detections.begin(), vd.detections.end(),
          [](const Detection& a, const Detection& b) { return a.bbox[4] > b.bbox[4]; });
      const std::vector<int> ids = match_detection_ids(vd.detections, va, camera, min_iou);
      r.ids.ids_by_view[va.view] = ids;
      for (int id : ids) r.false_positives += id == 0;
      for (const auto& a : va.annotations) {
        SimulatedPerson person;
        person.view = va.view;
        person.subject_id = a.id;
        for (const auto& k : a.keypoints) person.joints_in_image += k.vis != kOutsideImage;
        const auto found = std::find(ids.begin(), ids.end(), a.id);
        if (found == ids.end()) {
          person.miss = unmatched_reason(a, camera);
        } else {
          person.detection_index = static_cast<int>(found - ids.begin());
          const Detection& d = vd.detections[person.detection_index];
          for (int j = 0; j < kNumCocoJoints; ++j) {
            if (a.keypoints[j].vis == kOutsideImage) continue;
            if (d.keypoints[j].conf <= 0.0) {
              ++person.joints_dropped;
            } else {
              person.keypoint_errors_px.push_back(std::hypot(d.keypoints[j].u - a.keypoints[j].u,
                                                             d.keypoints[j].v - a.keypoints[j].v));
            }
          }
        }
        r.people.push_back(std::move(person));
      }
      r.detections.views.push_back(std::move(vd));
    }
    result.stats.add(r);
    result.ids.frames.emplace(frame, r.ids);
    result.detections.frames.emplace(frame, std::move(r.detections));
  }
  return result;
}

}  // namespace csrd
