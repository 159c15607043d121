#include "generator/detector_model.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "core/error.h"
#include "core/rng.h"

namespace csrd {
namespace {

// One row of the parameter table; exactly one of the member pointers is set.
struct ParamField {
  DetectorParamInfo info;
  double DetectorParams::*real = nullptr;
  int DetectorParams::*integer = nullptr;
};

const std::vector<ParamField>& param_fields() {
  using P = DetectorParams;
  static const std::vector<ParamField> fields = {
      {{"sigma_height_frac", "",
        "Keypoint noise sigma as a share of the person's height in pixels (bbox_full height)"},
       &P::sigma_height_frac},
      {{"sigma_min_px", "px",
        "Floor of the keypoint noise sigma (heatmap stride / sub-pixel limit)"},
       &P::sigma_min_px},
      {{"sigma_scale_face", "", "Sigma multiplier of nose, eyes and ears"}, &P::sigma_scale_face},
      {{"sigma_scale_shoulder", "", "Sigma multiplier of the shoulders"}, &P::sigma_scale_shoulder},
      {{"sigma_scale_hip", "", "Sigma multiplier of the hips"}, &P::sigma_scale_hip},
      {{"sigma_scale_elbow_knee", "", "Sigma multiplier of elbows and knees"},
       &P::sigma_scale_elbow_knee},
      {{"sigma_scale_wrist_ankle", "", "Sigma multiplier of wrists and ankles"},
       &P::sigma_scale_wrist_ankle},
      {{"occluded_sigma_scale", "",
        "Extra sigma multiplier of occluded (vis 1) joints that are kept"},
       &P::occluded_sigma_scale},
      {{"outlier_prob", "",
        "Probability that a joint's error is outlier_sigma_scale times larger (heavy tail)"},
       &P::outlier_prob},
      {{"outlier_sigma_scale", "", "Sigma multiplier of outlier joints"}, &P::outlier_sigma_scale},
      {{"left_right_swap_prob", "",
        "Probability that a person's left and right joints are swapped"},
       &P::left_right_swap_prob},
      {{"visible_conf_min", "", "Lowest confidence of a visible (vis 2) joint"},
       &P::visible_conf_min},
      {{"visible_conf_max", "", "Highest confidence of a visible joint"}, &P::visible_conf_max},
      {{"visible_drop_prob", "", "Probability that a visible joint is not detected"},
       &P::visible_drop_prob},
      {{"occluded_drop_prob", "", "Probability that an occluded (vis 1) joint is not detected"},
       &P::occluded_drop_prob},
      {{"occluded_conf_min", "", "Lowest confidence of a kept occluded joint"},
       &P::occluded_conf_min},
      {{"occluded_conf_max", "", "Highest confidence of a kept occluded joint"},
       &P::occluded_conf_max},
      {{"keypoint_threshold", "", "Joints with a lower confidence are reported as (0, 0, 0)"},
       &P::keypoint_threshold},
      {{"min_box_height_px", "px", "People whose visible box is lower are missed"},
       &P::min_box_height_px},
      {{"min_visible_fraction", "",
        "People with a lower visible_fraction are missed (only when the dataset has images)"},
       &P::min_visible_fraction},
      {{"min_visible_joints", "joints", "People with fewer visible (vis 2) joints are missed"},
       nullptr,
       &P::min_visible_joints},
      {{"miss_prob", "", "Probability that an otherwise detectable person is missed"},
       &P::miss_prob},
      {{"min_detected_joints", "joints",
        "Detections with fewer detected joints (after drops) are discarded"},
       nullptr,
       &P::min_detected_joints},
      {{"box_from_keypoints", "0/1",
        "1: box = box of the detected joints + margin (bottom-up detectors); 0: the ground-truth "
        "visible box"},
       nullptr,
       &P::box_from_keypoints},
      {{"box_margin_frac", "",
        "Box of the detected joints grown on every side by this share of its height"},
       &P::box_margin_frac},
      {{"instance_threshold", "", "Detections with a lower score are discarded"},
       &P::instance_threshold},
      {{"false_positives_per_image", "", "Expected number of false detections per image (Poisson)"},
       &P::false_positives_per_image},
      {{"false_positive_height_min_px", "px", "Smallest false detection height"},
       &P::false_positive_height_min_px},
      {{"false_positive_height_max_px", "px", "Largest false detection height"},
       &P::false_positive_height_max_px},
  };
  return fields;
}

const ParamField* find_field(const std::string& name) {
  for (const auto& f : param_fields())
    if (f.info.name == name) return &f;
  return nullptr;
}

// Joint groups in COCO order.
double joint_sigma_scale(const DetectorParams& p, int joint) {
  if (joint <= kRightEar) return p.sigma_scale_face;
  if (joint <= kRightShoulder) return p.sigma_scale_shoulder;
  if (joint == kLeftElbow || joint == kRightElbow || joint == kLeftKnee || joint == kRightKnee)
    return p.sigma_scale_elbow_knee;
  if (joint == kLeftHip || joint == kRightHip) return p.sigma_scale_hip;
  return p.sigma_scale_wrist_ankle;  // wrists, ankles
}

// OpenPifPaf's instance score: a weighted mean of the sorted joint confidences with the
// three best joints weighted 3x, so a few confident joints carry a detection.
double pifpaf_score(const std::array<DetectedKeypoint, kNumCocoJoints>& kps) {
  std::array<double, kNumCocoJoints> c;
  for (int j = 0; j < kNumCocoJoints; ++j) c[j] = kps[j].conf;
  std::sort(c.begin(), c.end(), std::greater<double>());
  double sum = 0.0, weights = 0.0;
  for (int j = 0; j < kNumCocoJoints; ++j) {
    const double w = j < 3 ? 3.0 : 1.0;
    sum += w * c[j];
    weights += w;
  }
  return std::clamp(sum / weights, 0.0, 1.0);
}

// Box of the detected joints grown by the margin, clipped to the image; false if no joint.
bool keypoint_box(const std::array<DetectedKeypoint, kNumCocoJoints>& kps, double margin_frac,
                  const PinholeCamera& camera, Box& box) {
  double x1 = 1e300, y1 = 1e300, x2 = -1e300, y2 = -1e300;
  int n = 0;
  for (const auto& k : kps) {
    if (k.conf <= 0.0) continue;
    x1 = std::min(x1, k.u), y1 = std::min(y1, k.v), x2 = std::max(x2, k.u), y2 = std::max(y2, k.v);
    ++n;
  }
  if (n == 0) return false;
  // The joints span eyes to ankles: the margin restores head top, feet and limbs' width.
  const double m = margin_frac * std::max(y2 - y1, x2 - x1);
  box = {std::max(0.0, x1 - m), std::max(0.0, y1 - m), std::min<double>(camera.width, x2 + m),
         std::min<double>(camera.height, y2 + m)};
  return true;
}

// Poisson draw by inversion; lambda is small.
int poisson(Rng& rng, double lambda) {
  if (lambda <= 0.0) return 0;
  const double u = rng.uniform();
  double p = std::exp(-lambda), cdf = p;
  int k = 0;
  while (u > cdf && k < 1000) {
    ++k;
    p *= lambda / k;
    cdf += p;
  }
  return k;
}

// A standing person's joints in a box of unit height (x from the centre, y from the top).
constexpr std::array<std::array<double, 2>, kNumCocoJoints> kStandingTemplate = {{
    {0.0, 0.07},
    {0.02, 0.055},
    {-0.02, 0.055},
    {0.04, 0.065},
    {-0.04, 0.065},
    {0.11, 0.19},
    {-0.11, 0.19},
    {0.14, 0.33},
    {-0.14, 0.33},
    {0.15, 0.46},
    {-0.15, 0.46},
    {0.07, 0.52},
    {-0.07, 0.52},
    {0.07, 0.73},
    {-0.07, 0.73},
    {0.07, 0.95},
    {-0.07, 0.95},
}};

// A false detection: a person-shaped keypoint set at a random place (a poster, a
// reflection, a tree trunk), with low confidences.
bool false_positive(Rng& rng, const DetectorParams& p, const PinholeCamera& camera, Detection& d) {
  const double h = rng.uniform(p.false_positive_height_min_px, p.false_positive_height_max_px);
  const double cx = rng.uniform(0.0, camera.width);
  const double top = rng.uniform(-0.2 * h, std::max(0.0, camera.height - 0.8 * h));
  for (int j = 0; j < kNumCocoJoints; ++j) {
    const double drop = rng.uniform(), conf = rng.uniform(p.occluded_conf_min, p.visible_conf_min);
    const double nu = rng.normal(0.0, 0.03 * h), nv = rng.normal(0.0, 0.03 * h);
    const double u = cx + kStandingTemplate[j][0] * h + nu,
                 v = top + kStandingTemplate[j][1] * h + nv;
    if (drop < 0.4 || conf < p.keypoint_threshold || !camera.in_image(u, v)) continue;
    d.keypoints[j] = {u, v, conf};
  }
  Box box;
  int n = 0;
  for (const auto& k : d.keypoints) n += k.conf > 0.0;
  if (n < std::max(1, p.min_detected_joints) ||
      !keypoint_box(d.keypoints, p.box_margin_frac, camera, box))
    return false;
  const double score = pifpaf_score(d.keypoints);
  if (score < p.instance_threshold) return false;
  d.bbox = {box[0], box[1], box[2], box[3], score};
  return true;
}

struct Candidate {
  Detection detection;
  int subject_id = 0;  // 0 = false positive
  int person = -1;     // index into the result's people
};

}  // namespace

const std::vector<DetectorParamInfo>& detector_param_infos() {
  static const std::vector<DetectorParamInfo> infos = [] {
    std::vector<DetectorParamInfo> v;
    for (const auto& f : param_fields()) v.push_back(f.info);
    return v;
  }();
  return infos;
}

std::vector<std::string> detector_model_names() { return {"none", "pifpaf", "hard"}; }

DetectorParams detector_params_for_model(const std::string& model, const std::string& source) {
  DetectorParams p;  // pifpaf defaults
  p.model = model;
  if (model == "pifpaf") return p;
  if (model == "none") {
    // Ground truth: exact joints, confidence 1 (visible) / 0.5 (occluded), the visible box.
    p.sigma_height_frac = 0.0, p.sigma_min_px = 0.0, p.outlier_prob = 0.0;
    p.left_right_swap_prob = 0.0;
    p.visible_conf_min = p.visible_conf_max = 1.0, p.visible_drop_prob = 0.0;
    p.occluded_drop_prob = 0.0, p.occluded_conf_min = p.occluded_conf_max = 0.5;
    p.keypoint_threshold = 0.0;
    p.min_box_height_px = 0.0, p.min_visible_fraction = 0.0, p.min_visible_joints = 0;
    p.miss_prob = 0.0, p.min_detected_joints = 0;
    p.box_from_keypoints = 0, p.instance_threshold = 0.0, p.false_positives_per_image = 0.0;
    return p;
  }
  if (model == "hard") {
    // A weaker detector or harder footage: blur, low light, crowds.
    p.sigma_height_frac = 0.03, p.sigma_min_px = 1.0, p.occluded_sigma_scale = 2.5;
    p.outlier_prob = 0.06, p.outlier_sigma_scale = 6.0, p.left_right_swap_prob = 0.06;
    p.visible_conf_min = 0.35, p.visible_conf_max = 0.9, p.visible_drop_prob = 0.08;
    p.occluded_drop_prob = 0.75, p.occluded_conf_min = 0.15, p.occluded_conf_max = 0.35;
    p.min_box_height_px = 50.0, p.min_visible_fraction = 0.3, p.min_visible_joints = 6;
    p.miss_prob = 0.08, p.min_detected_joints = 5, p.box_margin_frac = 0.15;
    p.false_positives_per_image = 0.5;
    return p;
  }
  std::string names;
  for (const auto& n : detector_model_names()) names += (names.empty() ? "" : ", ") + n;
  throw InputError(source, "--model",
                   "unknown detector model \"" + model + "\" (models: " + names + ")");
}

void set_detector_param(DetectorParams& params, const std::string& assignment,
                        const std::string& source) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(source, assignment, "expected name=value, e.g. sigma_height_frac=0.02");
  const std::string name = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  const ParamField* f = find_field(name);
  if (!f) throw InputError(source, name, "unknown detector parameter (see `csrd detect --params`)");
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(value))
    throw InputError(source, name, "\"" + text + "\" is not a finite number");
  if (f->real) {
    params.*(f->real) = value;
  } else {
    if (value != std::floor(value)) throw InputError(source, name, "expected an integer");
    params.*(f->integer) = static_cast<int>(value);
  }
}

double detector_param_value(const DetectorParams& params, const std::string& name) {
  const ParamField* f = find_field(name);
  CSRD_CHECK(f, "unknown detector parameter " + name);
  return f->real ? params.*(f->real) : params.*(f->integer);
}

void validate_detector_params(const DetectorParams& p, const std::string& source) {
  for (const auto& f : param_fields()) {
    const double v = detector_param_value(p, f.info.name);
    if (v < 0.0) throw InputError(source, f.info.name, "must not be negative");
  }
  const auto prob = [&](double v, const char* name) {
    if (v > 1.0)
      throw InputError(source, name, "is a probability or confidence, must be in [0, 1]");
  };
  prob(p.outlier_prob, "outlier_prob"), prob(p.left_right_swap_prob, "left_right_swap_prob");
  prob(p.visible_conf_min, "visible_conf_min"), prob(p.visible_conf_max, "visible_conf_max");
  prob(p.visible_drop_prob, "visible_drop_prob"), prob(p.occluded_drop_prob, "occluded_drop_prob");
  prob(p.occluded_conf_min, "occluded_conf_min"), prob(p.occluded_conf_max, "occluded_conf_max");
  prob(p.keypoint_threshold, "keypoint_threshold"),
      prob(p.min_visible_fraction, "min_visible_fraction");
  prob(p.miss_prob, "miss_prob"), prob(p.instance_threshold, "instance_threshold");
  // A detections file holds at most kMaxDetectionsPerView per view (core/detections.h).
  if (p.false_positives_per_image > 100.0)
    throw InputError(source, "false_positives_per_image", "at most 100 per image");
  if (p.visible_conf_min > p.visible_conf_max)
    throw InputError(source, "visible_conf_min", "must not exceed visible_conf_max");
  if (p.occluded_conf_min > p.occluded_conf_max)
    throw InputError(source, "occluded_conf_min", "must not exceed occluded_conf_max");
  if (p.false_positive_height_min_px > p.false_positive_height_max_px)
    throw InputError(source, "false_positive_height_min_px",
                     "must not exceed false_positive_height_max_px");
  if (p.box_from_keypoints != 0 && p.box_from_keypoints != 1)
    throw InputError(source, "box_from_keypoints", "must be 0 or 1");
  if (p.min_visible_joints > kNumCocoJoints || p.min_detected_joints > kNumCocoJoints)
    throw InputError(source, "min_visible_joints", "at most 17 joints");
}

std::string detector_params_markdown() {
  std::ostringstream out;
  out << "| parameter | unit | none | pifpaf | hard | meaning |\n|---|---|---|---|---|---|\n";
  const DetectorParams none = detector_params_for_model("none", ""),
                       pifpaf = detector_params_for_model("pifpaf", ""),
                       hard = detector_params_for_model("hard", "");
  for (const auto& f : param_fields()) {
    const auto v = [&](const DetectorParams& p) {
      std::ostringstream s;
      s << detector_param_value(p, f.info.name);
      return s.str();
    };
    out << "| `" << f.info.name << "` | " << f.info.unit << " | " << v(none) << " | " << v(pifpaf)
        << " | " << v(hard) << " | " << f.info.doc << " |\n";
  }
  return out.str();
}

const char* miss_reason_name(MissReason reason) {
  switch (reason) {
    case MissReason::kNone:
      return "detected";
    case MissReason::kTooSmall:
      return "too_small";
    case MissReason::kTooOccluded:
      return "too_occluded";
    case MissReason::kTooFewJoints:
      return "too_few_joints";
    case MissReason::kRandom:
      return "random";
    case MissReason::kLowScore:
      return "low_score";
    case MissReason::kNotMatched:
      return "not_matched";
  }
  return "?";
}

bool detector_visible_box(const ViewSubjectAnnotation& a, const PinholeCamera& camera, Box& box) {
  if (a.bbox_visible) {
    box = *a.bbox_visible;
  } else {
    box = {std::max(0.0, a.bbox_full[0]), std::max(0.0, a.bbox_full[1]),
           std::min<double>(camera.width, a.bbox_full[2]),
           std::min<double>(camera.height, a.bbox_full[3])};
  }
  return box[2] > box[0] && box[3] > box[1];
}

FrameDetectionResult simulate_frame_detections(const FrameAnnotation& frame,
                                               const DetectorParams& p, uint64_t seed) {
  FrameDetectionResult result;
  result.detections.frame = frame.frame;
  result.ids.frame = frame.frame;
  for (const auto& view : frame.views) {
    const CameraAnnotation* cam = frame.find_camera(view.view);
    CSRD_CHECK(cam, "frame " + std::to_string(frame.frame) + " has no camera for view " +
                        std::to_string(view.view));
    const PinholeCamera& camera = cam->camera;
    std::vector<Candidate> candidates;
    for (const auto& a : view.annotations) {
      SimulatedPerson person;
      person.view = view.view;
      person.subject_id = a.id;
      // Each person draws from its own stream so adding a person shifts nobody else.
      Rng rng = Rng::stream({seed, kDetectStream, static_cast<uint64_t>(frame.frame),
                             static_cast<uint64_t>(view.view), static_cast<uint64_t>(a.id)});
      int visible_joints = 0;
      for (const auto& k : a.keypoints) {
        person.joints_in_image += k.vis != kOutsideImage;
        visible_joints += k.vis == kVisible;
      }
      Box vbox;
      const bool has_box = detector_visible_box(a, camera, vbox);
      const bool swap = rng.bernoulli(p.left_right_swap_prob);
      const bool random_miss = rng.bernoulli(p.miss_prob);
      if (!has_box || vbox[3] - vbox[1] < p.min_box_height_px) {
        person.miss = MissReason::kTooSmall;
      } else if (a.visible_fraction && *a.visible_fraction < p.min_visible_fraction) {
        person.miss = MissReason::kTooOccluded;
      } else if (visible_joints < p.min_visible_joints) {
        person.miss = MissReason::kTooFewJoints;
      } else if (random_miss) {
        person.miss = MissReason::kRandom;
      }
      if (person.miss != MissReason::kNone) {
        result.people.push_back(person);
        continue;
      }
      const double height_px =
          std::min(a.bbox_full[3] - a.bbox_full[1], 2.0 * camera.height);  // near people: cap
      const double base_sigma = std::max(p.sigma_min_px, p.sigma_height_frac * height_px);
      Detection d;
      int detected = 0;
      for (int j = 0; j < kNumCocoJoints; ++j) {
        // A fixed number of draws per joint keeps the stream aligned whatever happens.
        const double u_drop = rng.uniform(), u_conf = rng.uniform(), u_outlier = rng.uniform();
        const double nx = rng.normal(), ny = rng.normal();
        const Keypoint& gt = a.keypoints[swap ? mirror_coco_joint(j) : j];
        if (gt.vis == kOutsideImage) continue;
        const bool visible = gt.vis == kVisible;
        if (u_drop < (visible ? p.visible_drop_prob : p.occluded_drop_prob)) continue;
        const double conf =
            visible ? p.visible_conf_min + (p.visible_conf_max - p.visible_conf_min) * u_conf
                    : p.occluded_conf_min + (p.occluded_conf_max - p.occluded_conf_min) * u_conf;
        if (conf <= 0.0 || conf < p.keypoint_threshold) continue;
        double sigma =
            base_sigma * joint_sigma_scale(p, j) * (visible ? 1.0 : p.occluded_sigma_scale);
        if (u_outlier < p.outlier_prob) sigma *= p.outlier_sigma_scale;
        // A detector reports joints inside the image only.
        const double u =
            std::clamp(gt.u + sigma * nx, 0.0, std::nextafter(double(camera.width), 0.0));
        const double v =
            std::clamp(gt.v + sigma * ny, 0.0, std::nextafter(double(camera.height), 0.0));
        d.keypoints[j] = {u, v, conf};
        ++detected;
      }
      for (int j = 0; j < kNumCocoJoints; ++j) {
        const Keypoint& truth = a.keypoints[j];
        if (truth.vis == kOutsideImage) continue;
        if (d.keypoints[j].conf <= 0.0) {
          ++person.joints_dropped;
        } else {
          person.keypoint_errors_px.push_back(
              std::hypot(d.keypoints[j].u - truth.u, d.keypoints[j].v - truth.v));
        }
      }
      Box box = vbox;
      if (detected < p.min_detected_joints ||
          (p.box_from_keypoints && !keypoint_box(d.keypoints, p.box_margin_frac, camera, box))) {
        person.miss = MissReason::kTooFewJoints;
        person.keypoint_errors_px.clear();
        person.joints_dropped = 0;
        result.people.push_back(person);
        continue;
      }
      const double score = pifpaf_score(d.keypoints);
      if (score < p.instance_threshold) {
        person.miss = MissReason::kLowScore;
        person.keypoint_errors_px.clear();
        person.joints_dropped = 0;
        result.people.push_back(person);
        continue;
      }
      d.bbox = {box[0], box[1], box[2], box[3], score};
      result.people.push_back(person);
      candidates.push_back({d, a.id, static_cast<int>(result.people.size()) - 1});
    }
    // False positives draw from stream id 0 (subject ids start at 1).
    Rng fp_rng = Rng::stream({seed, kDetectStream, static_cast<uint64_t>(frame.frame),
                              static_cast<uint64_t>(view.view), 0});
    const int n_fp = poisson(fp_rng, p.false_positives_per_image);
    for (int i = 0; i < n_fp; ++i) {
      Detection d;
      if (false_positive(fp_rng, p, camera, d)) {
        candidates.push_back({d, 0, -1});
        ++result.false_positives;
      }
    }
    // Detectors list their output by decreasing score.
    std::stable_sort(candidates.begin(), candidates.end(),
                     [](const Candidate& a, const Candidate& b) {
                       return a.detection.bbox[4] > b.detection.bbox[4];
                     });
    ViewDetections vd;
    vd.view = view.view;
    std::vector<int>& ids = result.ids.ids_by_view[view.view];
    for (const auto& c : candidates) {
      if (c.person >= 0)
        result.people[c.person].detection_index = static_cast<int>(vd.detections.size());
      vd.detections.push_back(c.detection);
      ids.push_back(c.subject_id);
    }
    result.detections.views.push_back(std::move(vd));
  }
  return result;
}

std::vector<FrameAnnotation> read_dataset_frames(const std::filesystem::path& root,
                                                 const DatasetManifest& manifest,
                                                 const Split& split) {
  std::vector<FrameAnnotation> frames;
  for (const auto& mf : manifest.frames) {
    if (!split.contains(mf.split)) continue;
    const auto path = frame_annotation_path(root, mf.frame);
    FrameAnnotation f = read_frame_annotation(path);
    if (f.frame != mf.frame)
      throw InputError(path.string(), "/frame",
                       "frame " + std::to_string(f.frame) +
                           " but dataset.json lists this file as frame " +
                           std::to_string(mf.frame));
    frames.push_back(std::move(f));
  }
  if (!split.is_all() && frames.empty())
    throw InputError((root / "dataset.json").string(), "--split",
                     "the dataset has no frame of split \"" + split.name() + "\"");
  return frames;
}

void DetectionStats::add(const FrameDetectionResult& r) {
  ++frames;
  images += static_cast<int>(r.detections.views.size());
  for (const auto& v : r.detections.views) detections += static_cast<int>(v.detections.size());
  false_positives += r.false_positives;
  for (const auto& person : r.people) {
    ++people;
    if (person.miss != MissReason::kNone) {
      ++misses[miss_reason_name(person.miss)];
      continue;
    }
    joints_in_image += person.joints_in_image;
    joints_dropped += person.joints_dropped;
    keypoint_errors_px.insert(keypoint_errors_px.end(), person.keypoint_errors_px.begin(),
                              person.keypoint_errors_px.end());
  }
}

double DetectionStats::keypoint_error_quantile_px(double q) const {
  if (keypoint_errors_px.empty()) return 0.0;
  std::vector<double> e = keypoint_errors_px;
  const size_t k = std::min(e.size() - 1, static_cast<size_t>(q * (e.size() - 1) + 0.5));
  std::nth_element(e.begin(), e.begin() + k, e.end());
  return e[k];
}

double DetectionStats::median_keypoint_error_px() const { return keypoint_error_quantile_px(0.5); }

std::string DetectionStats::summary() const {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(1);
  int missed = 0;
  for (const auto& [reason, n] : misses) missed += n;
  const auto pct = [](int a, int b) { return b ? 100.0 * a / b : 0.0; };
  out << "  " << frames << " frames, " << images << " images, " << people << " annotated people -> "
      << detections << " detections (" << detections - false_positives << " true, "
      << false_positives << " false positives)\n";
  out << "  missed " << missed << " of " << people << " (" << pct(missed, people) << "%)";
  for (const auto& [reason, n] : misses)
    out << ", " << reason << " " << n << " (" << pct(n, people) << "%)";
  out << "\n";
  out.precision(2);
  out << "  keypoints of detected people: median error " << median_keypoint_error_px()
      << " px, p90 " << keypoint_error_quantile_px(0.9) << " px over " << keypoint_errors_px.size()
      << " joints; dropped " << joints_dropped << " of " << joints_in_image << " in-image joints ("
      << pct(joints_dropped, joints_in_image) << "%)\n";
  return out.str();
}

DatasetDetections simulate_dataset_detections(const std::vector<FrameAnnotation>& frames,
                                              const DetectorParams& params, uint64_t seed) {
  DatasetDetections out;
  for (const auto& f : frames) {
    FrameDetectionResult r = simulate_frame_detections(f, params, seed);
    out.stats.add(r);
    out.ids.frames.emplace(f.frame, std::move(r.ids));
    out.detections.frames.emplace(f.frame, std::move(r.detections));
  }
  return out;
}

Json detector_params_json(const DetectorParams& params) {
  Json j;
  j["model"] = params.model;
  for (const auto& info : detector_param_infos())
    j[info.name] = detector_param_value(params, info.name);
  return j;
}

}  // namespace csrd
