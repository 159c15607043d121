#include "eval/detection_statistics.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "core/error.h"
#include "core/geometry.h"

namespace csrd {

namespace {

double area(const Box& b) { return std::max(0.0, b[2] - b[0]) * std::max(0.0, b[3] - b[1]); }

double intersection(const Box& a, const Box& b) {
  const Box i = {std::max(a[0], b[0]), std::max(a[1], b[1]), std::min(a[2], b[2]),
                 std::min(a[3], b[3])};
  return area(i);
}

double iou(const Box& a, const Box& b) {
  const double inter = intersection(a, b);
  const double uni = area(a) + area(b) - inter;
  return uni > 0 ? inter / uni : 0;
}

// Torso joints as (left, right) pairs: COCO l/r shoulder and hip.
constexpr std::array<std::pair<int, int>, 2> kTorsoPairs = {{{5, 6}, {11, 12}}};

int height_bucket(double h) { return h < 50 ? 0 : h < 100 ? 1 : h < 200 ? 2 : 3; }
int visible_bucket(double f) { return f < 0.25 ? 0 : f < 0.5 ? 1 : f < 0.75 ? 2 : 3; }

std::string fmt(double v, int digits = 1) {
  if (!std::isfinite(v)) return "-";
  std::ostringstream o;
  o << std::fixed << std::setprecision(digits) << v;
  return o.str();
}

std::string rate(const RateCount& r) {
  if (r.total == 0) return "-";
  return fmt(r.percent()) + " % (" + std::to_string(r.total) + ")";
}

}  // namespace

bool is_clean(const PersonViewContext& c) {
  return c.visible_height_px >= 50 && c.visible_fraction >= 0.5 && !c.truncated;
}

namespace {

// Sums of the detected torso joints' distances to the truth's, as given and left/right
// swapped, over the usable pairs (both joints in the image and detected, the truth's two
// at least 4 px apart: a person seen side on says nothing; with `visible_only` both
// visible, not behind something). Returns the usable pairs.
int torso_distances(const ViewSubjectAnnotation& truth, const Detection& d, double* direct,
                    double* swapped, bool visible_only = false) {
  *direct = *swapped = 0;
  int pairs = 0;
  auto dist = [](const DetectedKeypoint& k, const Keypoint& t) {
    return std::hypot(k.u - t.u, k.v - t.v);
  };
  for (const auto& [l, r] : kTorsoPairs) {
    const Keypoint &tl = truth.keypoints[l], &tr = truth.keypoints[r];
    const DetectedKeypoint &dl = d.keypoints[l], &dr = d.keypoints[r];
    if (tl.vis == kOutsideImage || tr.vis == kOutsideImage || dl.conf <= 0 || dr.conf <= 0)
      continue;
    if (visible_only && (tl.vis != kVisible || tr.vis != kVisible)) continue;
    if (std::hypot(tl.u - tr.u, tl.v - tr.v) < 4.0) continue;
    ++pairs;
    *direct += dist(dl, tl) + dist(dr, tr);
    *swapped += dist(dl, tr) + dist(dr, tl);
  }
  return pairs;
}

}  // namespace

int left_right_swap_decision(const ViewSubjectAnnotation& truth, const Detection& d) {
  double direct = 0, swapped = 0;
  if (torso_distances(truth, d, &direct, &swapped) == 0) return -1;
  return swapped < direct ? 1 : 0;
}

bool keypoints_on_other_person(const ViewAnnotation& view, size_t person, const Detection& d) {
  double direct = 0, swapped = 0;
  const int pairs = torso_distances(view.annotations[person], d, &direct, &swapped);
  if (pairs == 0) return false;
  // Per usable pair, so a person with fewer usable pairs is not favoured.
  const double own = std::min(direct, swapped) / pairs;
  // Only another person's visible joints count: the body of someone hidden right behind
  // projects where the detected person stands.
  for (size_t k = 0; k < view.annotations.size(); ++k) {
    if (k == person) continue;
    const int other_pairs = torso_distances(view.annotations[k], d, &direct, &swapped, true);
    if (other_pairs > 0 && std::min(direct, swapped) / other_pairs < own) return true;
  }
  return false;
}

double RateCount::percent() const {
  return total ? 100.0 * hits / total : std::numeric_limits<double>::quiet_NaN();
}

double DetectionStatistics::precision_percent() const {
  return detections ? 100.0 * (detections - false_positives) / detections
                    : std::numeric_limits<double>::quiet_NaN();
}

double DetectionStatistics::false_positives_per_image() const {
  return images ? static_cast<double>(false_positives) / images
                : std::numeric_limits<double>::quiet_NaN();
}

const std::vector<std::pair<std::string, std::vector<int>>>& joint_groups() {
  static const std::vector<std::pair<std::string, std::vector<int>>> groups = {
      {"head", {0, 1, 2, 3, 4}}, {"shoulders", {5, 6}}, {"elbows", {7, 8}},  {"wrists", {9, 10}},
      {"hips", {11, 12}},        {"knees", {13, 14}},   {"ankles", {15, 16}}};
  return groups;
}

DetectionStatistics detection_statistics(const std::vector<FrameAnnotation>& frames,
                                         const DetectionSet& detections, const DetectionIdSet& ids,
                                         const std::string& name) {
  DetectionStatistics s;
  s.name = name;
  std::map<int, const FrameAnnotation*> by_frame;
  for (const FrameAnnotation& f : frames) by_frame[f.frame] = &f;
  std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> errors;
  std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> confidences;
  std::vector<double> all_visible_errors, box_ious, box_height_ratios;
  for (const auto& [number, fd] : detections.frames) {
    auto it = by_frame.find(number);
    if (it == by_frame.end())
      throw InputError(name, "frame " + std::to_string(number), "not in the dataset's frames");
    const FrameAnnotation& frame = *it->second;
    const FrameDetectionIds* fid = ids.find_frame(number);
    if (!fid)
      throw InputError(name, "frame " + std::to_string(number), "missing from the id sidecar");
    ++s.frames;
    for (const ViewAnnotation& view : frame.views) {
      const CameraAnnotation* camera = frame.find_camera(view.view);
      if (!camera) continue;
      ++s.images;
      const ViewDetections* vd = fd.find_view(view.view);
      const std::vector<Detection> none;
      const std::vector<Detection>& dets = vd ? vd->detections : none;
      const std::vector<PersonViewContext> contexts = person_view_contexts(frame, view, *camera);
      std::map<int, const Detection*> detected;  // subject id -> its (first) detection
      for (size_t i = 0; i < dets.size(); ++i) {
        ++s.detections;
        const int id = fid->id_of(view.view, static_cast<int>(i));
        if (id != 0) {
          detected.emplace(id, &dets[i]);
          continue;
        }
        ++s.false_positives;
        const Box box = {dets[i].bbox[0], dets[i].bbox[1], dets[i].bbox[2], dets[i].bbox[3]};
        bool on_person = false;
        for (const PersonViewContext& c : contexts) on_person |= iou(box, c.visible_box) >= 0.3;
        s.duplicates += on_person;
      }
      for (size_t k = 0; k < view.annotations.size(); ++k) {
        const ViewSubjectAnnotation& a = view.annotations[k];
        const PersonViewContext& c = contexts[k];
        ++s.people;
        const auto d = detected.find(a.id);
        const bool hit = d != detected.end();
        s.recall.add(hit);
        s.recall_by_height[height_bucket(c.visible_height_px)].add(hit);
        if (c.has_visible_fraction)
          s.recall_by_visible[visible_bucket(c.visible_fraction)].add(hit);
        if (is_clean(c)) {
          s.recall_clean.add(hit);
          s.recall_clean_by_overlap[std::min(c.overlapping_people, 2)].add(hit);
        }
        if (!hit) continue;
        const Detection& det = *d->second;
        const Box det_box = {det.bbox[0], det.bbox[1], det.bbox[2], det.bbox[3]};
        box_ious.push_back(iou(det_box, c.visible_box));
        if (c.visible_height_px > 0)
          box_height_ratios.push_back((det_box[3] - det_box[1]) / c.visible_height_px);
        const int swap = left_right_swap_decision(a, det);
        const bool on_other = swap >= 0 && keypoints_on_other_person(view, k, det);
        if (swap >= 0) s.on_other_person.add(on_other);
        // Keypoints that sit on someone else read nobody's left and right: not a swap.
        if (swap >= 0 && !on_other) {
          s.swapped.add(swap == 1);
          if (frame.find_subject(a.id)) {
            s.swapped_by_facing[static_cast<int>(c.facing)].add(swap == 1);
            if (c.facing == Facing::kFront && c.has_visible_fraction)
              s.swapped_front_by_visibility[c.visible_fraction >= 0.9 ? 0 : 1].add(swap == 1);
          }
        }
        if (frame.find_subject(a.id))
          s.nose_confident_by_facing[static_cast<int>(c.facing)].add(det.keypoints[kNose].conf >=
                                                                     0.5);
        for (const auto& [group, joints] : joint_groups())
          for (int j : joints) {
            const Keypoint& t = a.keypoints[j];
            if (t.vis == kOutsideImage) continue;
            const DetectedKeypoint& k = det.keypoints[j];
            s.dropped_joints.add(k.conf <= 0);
            if (k.conf <= 0) continue;
            const double e = std::hypot(k.u - t.u, k.v - t.v);
            (t.vis == kVisible ? errors[group].first : errors[group].second).push_back(e);
            (t.vis == kVisible ? confidences[group].first : confidences[group].second)
                .push_back(k.conf);
            if (t.vis == kVisible) all_visible_errors.push_back(e);
          }
      }
    }
  }
  for (const auto& [group, joints] : joint_groups()) {
    s.joint_error_px[group] = {distribution_of(errors[group].first),
                               distribution_of(errors[group].second)};
    s.joint_conf[group] = {distribution_of(confidences[group].first),
                           distribution_of(confidences[group].second)};
  }
  s.joint_error_visible_px = distribution_of(all_visible_errors);
  s.box_iou_visible = distribution_of(box_ious);
  s.box_height_ratio = distribution_of(box_height_ratios);
  return s;
}

std::string detection_statistics_table(const std::vector<DetectionStatistics>& columns) {
  std::vector<std::pair<std::string, std::vector<std::string>>> rows;
  auto row = [&](const std::string& label, auto cell) {
    std::vector<std::string> cells;
    for (const DetectionStatistics& c : columns) cells.push_back(cell(c));
    rows.push_back({label, cells});
  };
  row("frames / images",
      [](const auto& c) { return std::to_string(c.frames) + " / " + std::to_string(c.images); });
  row("annotated people", [](const auto& c) { return std::to_string(c.people); });
  row("detections", [](const auto& c) { return std::to_string(c.detections); });
  row("precision", [](const auto& c) { return fmt(c.precision_percent()) + " %"; });
  row("false positives per image", [](const auto& c) {
    return fmt(c.false_positives_per_image(), 2) + " (" + std::to_string(c.duplicates) + " of " +
           std::to_string(c.false_positives) + " on people)";
  });
  row("recall, all people", [](const auto& c) { return rate(c.recall); });
  row("recall, clean people", [](const auto& c) { return rate(c.recall_clean); });
  const char* overlap[] = {"  clean, no other person on the box", "  clean, 1 other person",
                           "  clean, >= 2 other people"};
  for (int b = 0; b < 3; ++b)
    row(overlap[b], [b](const auto& c) { return rate(c.recall_clean_by_overlap[b]); });
  const char* heights[] = {"recall, visible height < 50 px", "recall, 50-100 px",
                           "recall, 100-200 px", "recall, >= 200 px"};
  for (int b = 0; b < 4; ++b)
    row(heights[b], [b](const auto& c) { return rate(c.recall_by_height[b]); });
  const char* visible[] = {"recall, < 25 % visible", "recall, 25-50 % visible",
                           "recall, 50-75 % visible", "recall, >= 75 % visible"};
  for (int b = 0; b < 4; ++b)
    row(visible[b], [b](const auto& c) { return rate(c.recall_by_visible[b]); });
  row("keypoints on another person", [](const auto& c) { return rate(c.on_other_person); });
  row("left/right swapped, all", [](const auto& c) { return rate(c.swapped); });
  const char* facing[] = {"  facing the camera", "  side on", "  back to the camera"};
  for (int b = 0; b < 3; ++b) {
    row(facing[b], [b](const auto& c) { return rate(c.swapped_by_facing[b]); });
    if (b != 0) continue;
    const char* visibility[] = {"    facing, >= 90 % visible", "    facing, < 90 % visible"};
    for (int k = 0; k < 2; ++k)
      row(visibility[k], [k](const auto& c) { return rate(c.swapped_front_by_visibility[k]); });
  }
  row("keypoint error, visible joints (median / p90 px)", [](const auto& c) {
    return fmt(c.joint_error_visible_px.median) + " / " + fmt(c.joint_error_visible_px.p90);
  });
  for (const auto& [group, joints] : joint_groups()) {
    row("  " + group + ", visible / occluded (median px)", [g = group](const auto& c) {
      const auto& e = c.joint_error_px.at(g);
      return fmt(e.visible.median) + " / " + fmt(e.occluded.median);
    });
  }
  for (const auto& [group, joints] : joint_groups()) {
    row("  " + group + " confidence, visible / occluded (median)", [g = group](const auto& c) {
      const auto& e = c.joint_conf.at(g);
      return fmt(e.visible.median, 2) + " / " + fmt(e.occluded.median, 2);
    });
  }
  const char* nose[] = {"nose confidence >= 0.5, facing the camera", "  side on",
                        "  back to the camera"};
  for (int b = 0; b < 3; ++b)
    row(nose[b], [b](const auto& c) { return rate(c.nose_confident_by_facing[b]); });
  row("in-image joints dropped", [](const auto& c) { return rate(c.dropped_joints); });
  row("box IoU with the visible box (median / p10)", [](const auto& c) {
    return fmt(c.box_iou_visible.median, 3) + " / " + fmt(c.box_iou_visible.p10, 3);
  });
  row("box height / visible height (p10 / median / p90)", [](const auto& c) {
    return fmt(c.box_height_ratio.p10, 2) + " / " + fmt(c.box_height_ratio.median, 2) + " / " +
           fmt(c.box_height_ratio.p90, 2);
  });

  size_t label_width = 0;
  std::vector<size_t> widths(columns.size(), 0);
  for (size_t i = 0; i < columns.size(); ++i) widths[i] = columns[i].name.size();
  for (const auto& [label, cells] : rows) {
    label_width = std::max(label_width, label.size());
    for (size_t i = 0; i < cells.size(); ++i) widths[i] = std::max(widths[i], cells[i].size());
  }
  std::ostringstream out;
  out << std::left << std::setw(static_cast<int>(label_width)) << "";
  for (size_t i = 0; i < columns.size(); ++i)
    out << "  " << std::right << std::setw(static_cast<int>(widths[i])) << columns[i].name;
  out << "\n";
  for (const auto& [label, cells] : rows) {
    out << std::left << std::setw(static_cast<int>(label_width)) << label;
    for (size_t i = 0; i < cells.size(); ++i)
      out << "  " << std::right << std::setw(static_cast<int>(widths[i])) << cells[i];
    out << "\n";
  }
  return out.str();
}

Json to_json(const DetectionStatistics& s) {
  auto r = [](const RateCount& c) { return Json{{"hits", c.hits}, {"total", c.total}}; };
  auto rates = [&](const auto& array) {
    Json a = Json::array();
    for (const RateCount& c : array) a.push_back(r(c));
    return a;
  };
  auto num = [](double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); };
  auto dist = [&](const Distribution& d) {
    return Json{{"count", d.count}, {"median", num(d.median)}, {"p90", num(d.p90)}};
  };
  Json j;
  j["format"] = "csrd-detection-statistics 1";
  j["name"] = s.name;
  j["frames"] = s.frames;
  j["images"] = s.images;
  j["people"] = s.people;
  j["detections"] = s.detections;
  j["false_positives"] = s.false_positives;
  j["false_positives_on_people"] = s.duplicates;
  j["recall"] = r(s.recall);
  j["recall_clean"] = r(s.recall_clean);
  j["recall_clean_by_overlap"] = rates(s.recall_clean_by_overlap);
  j["recall_by_height_px"] = rates(s.recall_by_height);
  j["recall_by_visible_fraction"] = rates(s.recall_by_visible);
  j["keypoints_on_other_person"] = r(s.on_other_person);
  j["swapped"] = r(s.swapped);
  j["swapped_by_facing"] = rates(s.swapped_by_facing);
  j["swapped_front_by_visibility"] = rates(s.swapped_front_by_visibility);
  j["joint_error_visible_px"] = dist(s.joint_error_visible_px);
  for (const auto& [group, e] : s.joint_error_px)
    j["joint_error_px"][group] = {{"visible", dist(e.visible)}, {"occluded", dist(e.occluded)}};
  for (const auto& [group, e] : s.joint_conf)
    j["joint_conf"][group] = {{"visible", dist(e.visible)}, {"occluded", dist(e.occluded)}};
  j["nose_confident_by_facing"] = rates(s.nose_confident_by_facing);
  j["dropped_joints"] = r(s.dropped_joints);
  auto spread = [&](const Distribution& d) {
    return Json{
        {"count", d.count}, {"p10", num(d.p10)}, {"median", num(d.median)}, {"p90", num(d.p90)}};
  };
  j["box_iou_visible"] = spread(s.box_iou_visible);
  j["box_height_ratio"] = spread(s.box_height_ratio);
  return j;
}

}  // namespace csrd
