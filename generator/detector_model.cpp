#include "generator/detector_model.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "core/error.h"
#include "core/rng.h"
#include "generator/scene_config.h"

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
      {{"sigma_scale_head", "", "Sigma multiplier of nose, eyes and ears"}, &P::sigma_scale_head},
      {{"sigma_scale_shoulders", "", "Sigma multiplier of the shoulders"},
       &P::sigma_scale_shoulders},
      {{"sigma_scale_elbows", "", "Sigma multiplier of the elbows"}, &P::sigma_scale_elbows},
      {{"sigma_scale_wrists", "", "Sigma multiplier of the wrists"}, &P::sigma_scale_wrists},
      {{"sigma_scale_hips", "", "Sigma multiplier of the hips"}, &P::sigma_scale_hips},
      {{"sigma_scale_knees", "", "Sigma multiplier of the knees"}, &P::sigma_scale_knees},
      {{"sigma_scale_ankles", "", "Sigma multiplier of the ankles"}, &P::sigma_scale_ankles},
      {{"offset_head_frac", "",
        "Mean offset of nose, eyes and ears down the image, as a share of the person's height"},
       &P::offset_head_frac},
      {{"offset_shoulders_frac", "",
        "Mean offset of the shoulders down the image (share of height)"},
       &P::offset_shoulders_frac},
      {{"offset_elbows_frac", "", "Mean offset of the elbows down the image (share of height)"},
       &P::offset_elbows_frac},
      {{"offset_wrists_frac", "", "Mean offset of the wrists down the image (share of height)"},
       &P::offset_wrists_frac},
      {{"offset_hips_frac", "", "Mean offset of the hips down the image (share of height)"},
       &P::offset_hips_frac},
      {{"offset_knees_frac", "", "Mean offset of the knees down the image (share of height)"},
       &P::offset_knees_frac},
      {{"offset_ankles_frac", "", "Mean offset of the ankles down the image (share of height)"},
       &P::offset_ankles_frac},
      {{"occluded_scale_head", "", "Extra sigma multiplier of kept occluded (vis 1) head joints"},
       &P::occluded_scale_head},
      {{"occluded_scale_shoulders", "", "The same for occluded shoulders"},
       &P::occluded_scale_shoulders},
      {{"occluded_scale_elbows", "", "The same for occluded elbows"}, &P::occluded_scale_elbows},
      {{"occluded_scale_wrists", "", "The same for occluded wrists"}, &P::occluded_scale_wrists},
      {{"occluded_scale_hips", "", "The same for occluded hips"}, &P::occluded_scale_hips},
      {{"occluded_scale_knees", "", "The same for occluded knees"}, &P::occluded_scale_knees},
      {{"occluded_scale_ankles", "", "The same for occluded ankles"}, &P::occluded_scale_ankles},
      {{"occluded_scale_overlap_1", "",
        "Occluded joints' sigma multiplier when one other person covers the person"},
       &P::occluded_scale_overlap_1},
      {{"occluded_scale_overlap_2", "", "The same when two or more other people cover the person"},
       &P::occluded_scale_overlap_2},

      {{"outlier_prob", "",
        "Probability that a joint's error is outlier_sigma_scale times larger (heavy tail)"},
       &P::outlier_prob},
      {{"outlier_prob_overlap_1", "", "The same for a person one other person covers"},
       &P::outlier_prob_overlap_1},
      {{"outlier_prob_overlap_2", "", "The same for a person two or more other people cover"},
       &P::outlier_prob_overlap_2},
      {{"outlier_sigma_scale", "", "Sigma multiplier of outlier joints"}, &P::outlier_sigma_scale},
      {{"swap_prob_front", "",
        "Probability that the left and right joints of a person facing the camera are swapped"},
       &P::swap_prob_front},
      {{"swap_prob_side", "", "The same for a person seen side on"}, &P::swap_prob_side},
      {{"swap_prob_back", "", "The same for a person with their back to the camera"},
       &P::swap_prob_back},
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
      {{"recall_model", "0/1",
        "1: detectable people are found with the logistic probability of the recall_* terms"},
       nullptr,
       &P::recall_model},
      {{"recall_bias", "logit", "Recall model: intercept (a person 100 px tall, fully visible)"},
       &P::recall_bias},
      {{"recall_log_height", "logit", "Recall model: per unit of l = ln(visible height / 100 px)"},
       &P::recall_log_height},
      {{"recall_height_lt50", "logit", "Recall model: visible height < 50 px"},
       &P::recall_height_lt50},
      {{"recall_height_50_100", "logit", "Recall model: visible height 50-100 px"},
       &P::recall_height_50_100},
      {{"recall_visible", "logit", "Recall model: per unit of (visible fraction - 1)"},
       &P::recall_visible},
      {{"recall_visible_lt25", "logit", "Recall model: less than 25 % visible"},
       &P::recall_visible_lt25},
      {{"recall_visible_25_50", "logit", "Recall model: 25-50 % visible"},
       &P::recall_visible_25_50},
      {{"recall_visible_50_75", "logit", "Recall model: 50-75 % visible"},
       &P::recall_visible_50_75},
      {{"recall_log_height_visible", "logit",
        "Recall model: per unit of l * (visible fraction - 1)"},
       &P::recall_log_height_visible},
      {{"recall_overlap_1", "logit", "Recall model: one other person covers >= 10 % of the box"},
       &P::recall_overlap_1},
      {{"recall_overlap_2", "logit", "Recall model: two or more other people cover the box"},
       &P::recall_overlap_2},
      {{"recall_truncated", "logit", "Recall model: the person is cut by the image border"},
       &P::recall_truncated},
      {{"min_detected_joints", "joints",
        "Detections with fewer detected joints (after drops) are discarded"},
       nullptr,
       &P::min_detected_joints},
      {{"box_from_keypoints", "0/1",
        "1: box = box of the detected joints + margin (bottom-up detectors); 0: the visible box "
        "moved by the box_* terms (box detectors; with them all zero, the exact visible box)"},
       nullptr,
       &P::box_from_keypoints},
      {{"box_margin_frac", "",
        "Box of the detected joints grown on every side by this share of its height"},
       &P::box_margin_frac},
      {{"box_offset_x_frac", "",
        "Visible-box model (box_from_keypoints 0): mean outward move of the left and right "
        "edges, as a share of the visible box height"},
       &P::box_offset_x_frac},
      {{"box_offset_top_frac", "", "The same for the top edge (outward = up)"},
       &P::box_offset_top_frac},
      {{"box_offset_bottom_frac", "", "The same for the bottom edge (outward = down)"},
       &P::box_offset_bottom_frac},
      {{"box_sigma_x_frac", "",
        "Visible-box model: sd of the left and right edges' moves (share of the visible box "
        "height) for a fully visible person"},
       &P::box_sigma_x_frac},
      {{"box_sigma_top_frac", "", "The same for the top edge"}, &P::box_sigma_top_frac},
      {{"box_sigma_bottom_frac", "", "The same for the bottom edge"}, &P::box_sigma_bottom_frac},
      {{"box_sigma_occluded_scale", "",
        "Visible-box model: the edge sds grow by this factor per unit of hidden fraction "
        "(x (1 + scale (1 - visible_fraction)))"},
       &P::box_sigma_occluded_scale},
      {{"box_outlier_prob", "", "Visible-box model: probability that an edge's move is an outlier"},
       &P::box_outlier_prob},
      {{"box_outlier_sigma_scale", "", "Visible-box model: sd multiplier of outlier edge moves"},
       &P::box_outlier_sigma_scale},
      {{"instance_threshold", "", "Detections with a lower score are discarded"},
       &P::instance_threshold},
      {{"duplicate_prob", "",
        "Probability that a detected person gets a second, lower-scored detection (a false "
        "positive on that person)"},
       &P::duplicate_prob},
      {{"duplicate_sigma_frac", "",
        "Joint noise of a duplicate detection, as a share of the person's height"},
       &P::duplicate_sigma_frac},
      {{"false_positives_per_image", "",
        "Expected number of false detections on the background per image (Poisson)"},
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

// The joint group of COCO joint j: 0 head, 1 shoulders, 2 elbows, 3 wrists, 4 hips,
// 5 knees, 6 ankles.
int joint_group(int j) { return j <= kRightEar ? 0 : 1 + (j - kLeftShoulder) / 2; }

double joint_sigma_scale(const DetectorParams& p, int joint) {
  const double scales[] = {p.sigma_scale_head,   p.sigma_scale_shoulders, p.sigma_scale_elbows,
                           p.sigma_scale_wrists, p.sigma_scale_hips,      p.sigma_scale_knees,
                           p.sigma_scale_ankles};
  return scales[joint_group(joint)];
}

double joint_occluded_scale(const DetectorParams& p, int joint) {
  const double scales[] = {p.occluded_scale_head,   p.occluded_scale_shoulders,
                           p.occluded_scale_elbows, p.occluded_scale_wrists,
                           p.occluded_scale_hips,   p.occluded_scale_knees,
                           p.occluded_scale_ankles};
  return scales[joint_group(joint)];
}

double joint_offset_frac(const DetectorParams& p, int joint) {
  const double offsets[] = {p.offset_head_frac,   p.offset_shoulders_frac, p.offset_elbows_frac,
                            p.offset_wrists_frac, p.offset_hips_frac,      p.offset_knees_frac,
                            p.offset_ankles_frac};
  return offsets[joint_group(joint)];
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

// The visible box as a box detector reports it: each edge moved outward by
// (offset + sigma * z) * visible height. Edges on the image border stay there (the detector
// sees the person cut by it); a move that would empty the box leaves that axis exact.
Box noisy_visible_box(const Box& visible, double visible_fraction, const DetectorParams& p,
                      const PinholeCamera& camera, Rng& rng) {
  const double h = visible[3] - visible[1];
  const double grow =
      1.0 + p.box_sigma_occluded_scale * (1.0 - std::clamp(visible_fraction, 0.0, 1.0));
  const double offsets[4] = {p.box_offset_x_frac, p.box_offset_top_frac, p.box_offset_x_frac,
                             p.box_offset_bottom_frac};
  const double sigmas[4] = {p.box_sigma_x_frac, p.box_sigma_top_frac, p.box_sigma_x_frac,
                            p.box_sigma_bottom_frac};
  const double border[4] = {0.0, 0.0, static_cast<double>(camera.width),
                            static_cast<double>(camera.height)};
  Box box = visible;
  for (int e = 0; e < 4; ++e) {
    // Fixed draws per edge keep the stream aligned.
    const double z = rng.normal(), u = rng.uniform();
    if (std::abs(visible[e] - border[e]) < 0.5) continue;
    const double sigma =
        sigmas[e] * grow * (u < p.box_outlier_prob ? p.box_outlier_sigma_scale : 1.0);
    const double outward = (offsets[e] + sigma * z) * h;
    box[e] = std::clamp(visible[e] + (e < 2 ? -outward : outward), 0.0, border[e & 1 ? 3 : 2]);
  }
  for (int lo = 0; lo < 2; ++lo)
    if (box[lo + 2] - box[lo] < 1.0) box[lo] = visible[lo], box[lo + 2] = visible[lo + 2];
  return box;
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

// A second detection of the same person: its joints moved, its box from them, a lower score.
bool duplicate_of(const Detection& d, const DetectorParams& p, double height_px,
                  const PinholeCamera& camera, Rng& rng, Detection& dup) {
  const double sigma = p.duplicate_sigma_frac * height_px;
  for (int j = 0; j < kNumCocoJoints; ++j) {
    const double nx = rng.normal(), ny = rng.normal();
    if (d.keypoints[j].conf <= 0.0) continue;
    dup.keypoints[j] = {
        std::clamp(d.keypoints[j].u + sigma * nx, 0.0, std::nextafter(double(camera.width), 0.0)),
        std::clamp(d.keypoints[j].v + sigma * ny, 0.0, std::nextafter(double(camera.height), 0.0)),
        d.keypoints[j].conf};
  }
  const double score = d.bbox[4] * rng.uniform(0.3, 0.9);
  Box box;
  if (p.box_from_keypoints) {
    if (!keypoint_box(dup.keypoints, p.box_margin_frac, camera, box)) return false;
  } else {
    // A box detector's second box on the person: its edges moved as much as the joints.
    const double limits[4] = {double(camera.width), double(camera.height), double(camera.width),
                              double(camera.height)};
    for (int e = 0; e < 4; ++e)
      box[e] = std::clamp(d.bbox[e] + sigma * rng.normal(), 0.0, limits[e]);
    if (box[2] - box[0] < 1.0 || box[3] - box[1] < 1.0) return false;
  }
  dup.bbox = {box[0], box[1], box[2], box[3], score};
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

const std::vector<DetectorModelInfo>& detector_models() {
  static const std::vector<DetectorModelInfo> models = {
      {"none", DetectorModelKind::kSimulated, "ground truth: exact joints, the visible box"},
      {"pifpaf", DetectorModelKind::kSimulated, "OpenPifPaf-like noise, drops and misses"},
      {"hard", DetectorModelKind::kSimulated, "a weaker detector or harder footage"},
      {"movenet", DetectorModelKind::kCalibrated,
       "calibrated against the real detector, assets/models/detector_movenet.json"},
      {"real", DetectorModelKind::kReal,
       "a pretrained detector run on the images, docs/detections.md; set up by "
       "scripts/setup_real_detector.sh"},
  };
  return models;
}

std::vector<std::string> detector_model_names() {
  std::vector<std::string> names;
  for (const DetectorModelInfo& m : detector_models()) names.push_back(m.name);
  return names;
}

std::string detector_models_help() {
  std::string text;
  for (const DetectorModelInfo& m : detector_models())
    text += (text.empty() ? "" : ", ") + m.name + " (" + m.description + ")";
  return text + ", or a calibration file of csrd calibrate-detector";
}

bool is_real_detector_model(const std::string& model) {
  for (const DetectorModelInfo& m : detector_models())
    if (m.name == model) return m.kind == DetectorModelKind::kReal;
  return false;
}

std::filesystem::path detector_calibration_path(const std::string& model) {
  return data_dir() / "assets" / "models" / ("detector_" + model + ".json");
}

DetectorParams detector_params_for_model(const std::string& model, const std::string& source) {
  const bool is_file = model.size() > 5 && model.substr(model.size() - 5) == ".json";
  const DetectorModelInfo* info = nullptr;
  for (const DetectorModelInfo& m : detector_models())
    if (m.name == model) info = &m;
  if (info && info->kind == DetectorModelKind::kReal)
    throw InputError(source, "--model",
                     "the real detector \"" + model + "\" has no simulation parameters");
  if (is_file || (info && info->kind == DetectorModelKind::kCalibrated)) {
    const std::filesystem::path path =
        is_file ? std::filesystem::path(model) : detector_calibration_path(model);
    if (!std::filesystem::exists(path))
      throw InputError(path.string(), "",
                       "detector calibration file not found (--model " + model +
                           (is_file ? "" : "; it ships with csrd") + ")");
    const DetectorParams p = detector_params_from_json(read_json_file(path), path.string());
    validate_detector_params(p, path.string());
    return p;
  }
  DetectorParams p;  // pifpaf defaults
  p.model = model;
  if (model == "pifpaf") return p;
  if (model == "none") {
    // Ground truth: exact joints, confidence 1 (visible) / 0.5 (occluded), the visible box.
    p.sigma_height_frac = 0.0, p.sigma_min_px = 0.0;
    p.outlier_prob = p.outlier_prob_overlap_1 = p.outlier_prob_overlap_2 = 0.0;
    p.swap_prob_front = p.swap_prob_side = p.swap_prob_back = 0.0;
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
    p.sigma_height_frac = 0.03, p.sigma_min_px = 1.0;
    for (double* s : {&p.occluded_scale_head, &p.occluded_scale_shoulders, &p.occluded_scale_elbows,
                      &p.occluded_scale_wrists, &p.occluded_scale_hips, &p.occluded_scale_knees,
                      &p.occluded_scale_ankles})
      *s = 2.5;
    p.outlier_prob = p.outlier_prob_overlap_1 = p.outlier_prob_overlap_2 = 0.06;
    p.outlier_sigma_scale = 6.0;
    p.swap_prob_front = p.swap_prob_side = p.swap_prob_back = 0.06;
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
                   "unknown detector model \"" + model + "\" (models: " + names +
                       ", or a calibration .json file)");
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
    if (!std::isfinite(v)) throw InputError(source, f.info.name, "must be a finite number");
    // Logits and offsets are signed.
    const bool is_signed =
        (f.info.name.rfind("recall_", 0) == 0 && f.info.name != "recall_model") ||
        f.info.name.rfind("offset_", 0) == 0 || f.info.name.rfind("box_offset_", 0) == 0;
    if (!is_signed && v < 0.0) throw InputError(source, f.info.name, "must not be negative");
  }
  const auto prob = [&](double v, const char* name) {
    if (v > 1.0)
      throw InputError(source, name, "is a probability or confidence, must be in [0, 1]");
  };
  prob(p.outlier_prob, "outlier_prob"), prob(p.swap_prob_front, "swap_prob_front");
  prob(p.outlier_prob_overlap_1, "outlier_prob_overlap_1");
  prob(p.outlier_prob_overlap_2, "outlier_prob_overlap_2");
  prob(p.swap_prob_side, "swap_prob_side"), prob(p.swap_prob_back, "swap_prob_back");
  prob(p.duplicate_prob, "duplicate_prob"), prob(p.box_outlier_prob, "box_outlier_prob");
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
  if (p.recall_model != 0 && p.recall_model != 1)
    throw InputError(source, "recall_model", "must be 0 or 1");
  if (p.min_visible_joints > kNumCocoJoints || p.min_detected_joints > kNumCocoJoints)
    throw InputError(source, "min_visible_joints", "at most 17 joints");
}

std::string detector_params_markdown() {
  // One column per model with parameters, in the registry's order.
  std::vector<std::pair<std::string, DetectorParams>> models;
  for (const DetectorModelInfo& m : detector_models())
    if (m.kind != DetectorModelKind::kReal)
      models.emplace_back(m.name, detector_params_for_model(m.name, ""));
  std::ostringstream out;
  out << "| parameter | unit |";
  for (const auto& [name, p] : models) out << " " << name << " |";
  out << " meaning |\n|---|---|";
  for (size_t i = 0; i < models.size(); ++i) out << "---|";
  out << "---|\n";
  for (const auto& f : param_fields()) {
    out << "| `" << f.info.name << "` | " << f.info.unit << " |";
    for (const auto& [name, p] : models) out << " " << detector_param_value(p, f.info.name) << " |";
    out << " " << f.info.doc << " |\n";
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
    case MissReason::kRecallModel:
      return "recall_model";
  }
  return "?";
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
    const std::vector<PersonViewContext> contexts = person_view_contexts(frame, view, *cam);
    for (size_t k = 0; k < view.annotations.size(); ++k) {
      const ViewSubjectAnnotation& a = view.annotations[k];
      const PersonViewContext& context = contexts[k];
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
      const Box& vbox = context.visible_box;
      const bool has_box = vbox[2] > vbox[0] && vbox[3] > vbox[1];
      const double swap_probs[kNumFacings] = {p.swap_prob_front, p.swap_prob_side,
                                              p.swap_prob_back};
      const bool swap = rng.bernoulli(swap_probs[static_cast<int>(context.facing)]);
      const bool random_miss = rng.bernoulli(p.miss_prob);
      if (!has_box || vbox[3] - vbox[1] < p.min_box_height_px) {
        person.miss = MissReason::kTooSmall;
      } else if (a.visible_fraction && *a.visible_fraction < p.min_visible_fraction) {
        person.miss = MissReason::kTooOccluded;
      } else if (visible_joints < p.min_visible_joints) {
        person.miss = MissReason::kTooFewJoints;
      } else if (random_miss) {
        person.miss = MissReason::kRandom;
      } else if (p.recall_model && !rng.bernoulli(recall_probability(p, context))) {
        person.miss = MissReason::kRecallModel;
      }
      if (person.miss != MissReason::kNone) {
        result.people.push_back(person);
        continue;
      }
      const double height_px =
          std::min(a.bbox_full[3] - a.bbox_full[1], 2.0 * camera.height);  // near people: cap
      const double base_sigma = std::max(p.sigma_min_px, p.sigma_height_frac * height_px);
      const double occluded_crowd = context.overlapping_people == 0   ? 1.0
                                    : context.overlapping_people == 1 ? p.occluded_scale_overlap_1
                                                                      : p.occluded_scale_overlap_2;
      const double outlier_prob = context.overlapping_people == 0   ? p.outlier_prob
                                  : context.overlapping_people == 1 ? p.outlier_prob_overlap_1
                                                                    : p.outlier_prob_overlap_2;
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
        double sigma = base_sigma * joint_sigma_scale(p, j) *
                       (visible ? 1.0 : joint_occluded_scale(p, j) * occluded_crowd);
        if (u_outlier < outlier_prob) sigma *= p.outlier_sigma_scale;
        // A detector reports joints inside the image only.
        const double u =
            std::clamp(gt.u + sigma * nx, 0.0, std::nextafter(double(camera.width), 0.0));
        const double v = std::clamp(gt.v + joint_offset_frac(p, j) * height_px + sigma * ny, 0.0,
                                    std::nextafter(double(camera.height), 0.0));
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
      if (!p.box_from_keypoints) {
        Rng box_rng = Rng::stream({seed, kDetectBoxStream, static_cast<uint64_t>(frame.frame),
                                   static_cast<uint64_t>(view.view), static_cast<uint64_t>(a.id)});
        box = noisy_visible_box(vbox, context.has_visible_fraction ? context.visible_fraction : 1.0,
                                p, camera, box_rng);
      }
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
      if (p.duplicate_prob > 0.0 && rng.bernoulli(p.duplicate_prob)) {
        Detection dup;
        if (duplicate_of(d, p, height_px, camera, rng, dup)) {
          candidates.push_back({dup, 0, -1});
          ++result.false_positives;
        }
      }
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

DetectorParams detector_params_from_json(const Json& json, const std::string& file) {
  if (!json.is_object())
    throw InputError(file, "", "expected a JSON object of detector parameters");
  const Json& params = json.contains("params") ? json["params"] : json;
  if (!params.is_object()) throw InputError(file, "/params", "expected an object");
  DetectorParams p;
  if (!params.contains("model") || !params["model"].is_string())
    throw InputError(file, "/params/model", "expected the model's name (a string)");
  p.model = params["model"].get<std::string>();
  for (const auto& [name, value] : params.items()) {
    if (name == "model") continue;
    const ParamField* f = find_field(name);
    if (!f) throw InputError(file, "/params/" + name, "unknown detector parameter");
    if (!value.is_number()) throw InputError(file, "/params/" + name, "expected a number");
    const double v = value.get<double>();
    if (f->real) {
      p.*(f->real) = v;
    } else {
      if (v != std::floor(v)) throw InputError(file, "/params/" + name, "expected an integer");
      p.*(f->integer) = static_cast<int>(v);
    }
  }
  for (const auto& f : param_fields())
    if (!params.contains(f.info.name))
      throw InputError(file, "/params/" + f.info.name,
                       "missing (a calibration file lists every parameter)");
  return p;
}

double recall_probability(const DetectorParams& p, const PersonViewContext& c) {
  const double l = std::log(std::max(1.0, c.visible_height_px) / 100.0);
  const double h = c.visible_height_px, v = c.visible_fraction;
  const double logit = p.recall_bias + p.recall_log_height * l +
                       (h < 50 ? p.recall_height_lt50 : 0.0) +
                       (h >= 50 && h < 100 ? p.recall_height_50_100 : 0.0) +
                       p.recall_visible * (v - 1.0) + (v < 0.25 ? p.recall_visible_lt25 : 0.0) +
                       (v >= 0.25 && v < 0.5 ? p.recall_visible_25_50 : 0.0) +
                       (v >= 0.5 && v < 0.75 ? p.recall_visible_50_75 : 0.0) +
                       p.recall_log_height_visible * l * (v - 1.0) +
                       (c.overlapping_people == 1 ? p.recall_overlap_1 : 0.0) +
                       (c.overlapping_people >= 2 ? p.recall_overlap_2 : 0.0) +
                       (c.truncated ? p.recall_truncated : 0.0);
  return 1.0 / (1.0 + std::exp(-logit));
}

}  // namespace csrd
