#include "suite/detector_calibration.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>

#include "core/error.h"
#include "core/person_view_context.h"
#include "eval/detection_statistics.h"

namespace csrd {

namespace {

constexpr int kGroups = 7;  // joint_groups() order: head ... ankles

int group_of(int joint) { return joint <= kRightEar ? 0 : 1 + (joint - kLeftShoulder) / 2; }

double median_of(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  const size_t k = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

double quantile_of(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

double logit(double p) {
  p = std::clamp(p, 1e-4, 1.0 - 1e-4);
  return std::log(p / (1.0 - p));
}

// One annotated person of one view and what the real detector did with it.
struct PersonSample {
  const ViewSubjectAnnotation* truth = nullptr;
  const CameraAnnotation* camera = nullptr;
  PersonViewContext context;
  const Detection* detection = nullptr;  // matched by the sidecar, or null
};

std::vector<PersonSample> person_samples(const std::vector<FrameAnnotation>& frames,
                                         const DetectionSet& detections,
                                         const DetectionIdSet& ids) {
  std::vector<PersonSample> out;
  for (const FrameAnnotation& frame : frames) {
    const FrameDetections* fd = detections.find_frame(frame.frame);
    const FrameDetectionIds* fid = ids.find_frame(frame.frame);
    if (!fd || !fid) continue;
    for (const ViewAnnotation& view : frame.views) {
      const CameraAnnotation* camera = frame.find_camera(view.view);
      if (!camera) continue;
      std::map<int, const Detection*> by_id;
      if (const ViewDetections* vd = fd->find_view(view.view))
        for (size_t i = 0; i < vd->detections.size(); ++i)
          if (const int id = fid->id_of(view.view, static_cast<int>(i)))
            by_id.emplace(id, &vd->detections[i]);
      const std::vector<PersonViewContext> contexts = person_view_contexts(frame, view, *camera);
      for (size_t k = 0; k < view.annotations.size(); ++k) {
        PersonSample s;
        s.truth = &view.annotations[k];
        s.camera = camera;
        s.context = contexts[k];
        const auto it = by_id.find(s.truth->id);
        s.detection = it == by_id.end() ? nullptr : it->second;
        out.push_back(s);
      }
    }
  }
  return out;
}

// The person height the simulation scales noise by (detector_model.cpp).
double noise_height_px(const PersonSample& s) {
  const auto& b = s.truth->bbox_full;
  return std::min(b[3] - b[1], 2.0 * s.camera->camera.height);
}

// CDF of the noise radius in units of sigma: Rayleigh(1) with probability 1 - q,
// Rayleigh(k) with q.
double mixture_cdf(double z, double q, double k) {
  return (1.0 - q) * (1.0 - std::exp(-0.5 * z * z)) + q * (1.0 - std::exp(-0.5 * z * z / (k * k)));
}

double mixture_quantile(double p, double q, double k) {
  double lo = 0.0, hi = 100.0;
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    (mixture_cdf(mid, q, k) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

std::array<double*, kGroups> visible_scales(DetectorParams& p) {
  return {&p.sigma_scale_head,   &p.sigma_scale_shoulders, &p.sigma_scale_elbows,
          &p.sigma_scale_wrists, &p.sigma_scale_hips,      &p.sigma_scale_knees,
          &p.sigma_scale_ankles};
}

std::array<double*, kGroups> occluded_scales(DetectorParams& p) {
  return {&p.occluded_scale_head,   &p.occluded_scale_shoulders, &p.occluded_scale_elbows,
          &p.occluded_scale_wrists, &p.occluded_scale_hips,      &p.occluded_scale_knees,
          &p.occluded_scale_ankles};
}

// Calls fn(sample, joint, truth, detected, person height) for every detected in-image joint
// of the matched people (of those not left/right swapped when skip_swapped).
template <typename Fn>
void for_each_detected_joint(const std::vector<PersonSample>& samples, bool skip_swapped, Fn fn) {
  for (const PersonSample& s : samples) {
    if (!s.detection) continue;
    if (skip_swapped && left_right_swap_decision(*s.truth, *s.detection) == 1) continue;
    const double h = noise_height_px(s);
    if (!(h > 1.0)) continue;
    for (int j = 0; j < kNumCocoJoints; ++j) {
      const Keypoint& t = s.truth->keypoints[j];
      const DetectedKeypoint& k = s.detection->keypoints[j];
      if (t.vis != kOutsideImage && k.conf > 0) fn(s, j, t, k, h);
    }
  }
}

// Joint noise: offsets, per-group scales, occluded scale and the heavy tail, from the
// non-swapped real detections.
void fit_keypoint_noise(const std::vector<PersonSample>& samples, DetectorParams& p) {
  std::array<std::vector<double>, kGroups> dv_visible;
  for_each_detected_joint(
      samples, true,
      [&](const PersonSample&, int j, const Keypoint& t, const DetectedKeypoint& k, double h) {
        if (t.vis == kVisible) dv_visible[group_of(j)].push_back((k.v - t.v) / h);
      });
  std::array<double, kGroups> offset{};
  for (int g = 0; g < kGroups; ++g)
    offset[g] = dv_visible[g].empty() ? 0.0 : median_of(dv_visible[g]);
  // Radii about the offset point, in units of the person height.
  std::array<std::vector<double>, kGroups> r_visible, r_occluded;
  std::array<std::vector<std::pair<int, double>>, kGroups> r_visible_by_crowd;  // (class, r)
  for_each_detected_joint(
      samples, true,
      [&](const PersonSample& s, int j, const Keypoint& t, const DetectedKeypoint& k, double h) {
        const double r = std::hypot(k.u - t.u, k.v - (t.v + offset[group_of(j)] * h)) / h;
        (t.vis == kVisible ? r_visible : r_occluded)[group_of(j)].push_back(r);
        if (t.vis == kVisible)
          r_visible_by_crowd[group_of(j)].push_back({std::min(s.context.overlapping_people, 2), r});
      });
  std::vector<double> all;
  for (const auto& g : r_visible) all.insert(all.end(), g.begin(), g.end());
  if (all.size() < 50)
    throw InputError("calibration", "detections", "fewer than 50 matched visible joints to fit on");
  const double median_all = median_of(all);
  std::array<double, kGroups> scale{};
  for (int g = 0; g < kGroups; ++g)
    scale[g] = r_visible[g].size() >= 10 ? median_of(r_visible[g]) / median_all : 1.0;
  // Heavy tail: the (q, k) whose quantiles fit the normalised radii best, then sigma so
  // that the mixture's median is the measured one.
  std::vector<double> z;
  for (int g = 0; g < kGroups; ++g)
    for (double r : r_visible[g]) z.push_back(r / scale[g] / median_all);
  const std::array<double, 4> probs = {0.5, 0.75, 0.9, 0.97};
  std::array<double, 4> measured{};
  for (size_t i = 0; i < probs.size(); ++i) measured[i] = quantile_of(z, probs[i]);
  double best = 1e300, best_q = 0.0, best_k = 1.0;
  for (int iq = 0; iq <= 60; ++iq)
    for (int ik = 0; ik <= 40; ++ik) {
      const double q = 0.005 * iq, k = 2.0 + 0.5 * ik;
      const double m = mixture_quantile(0.5, q, k);
      double err = 0.0;
      for (size_t i = 1; i < probs.size(); ++i) {
        const double d =
            std::log(mixture_quantile(probs[i], q, k) / m) - std::log(measured[i] / measured[0]);
        err += d * d;
      }
      if (err < best) best = err, best_q = q, best_k = k;
    }
  // The tail by crowding: the share of radii beyond 4 medians (where the Gaussian part
  // has ~1e-4 of its mass) per class scales the fitted outlier probability.
  std::array<int, 3> tail{}, count{};
  int tail_all = 0;
  for (int g = 0; g < kGroups; ++g)
    for (const auto& [crowd, r] : r_visible_by_crowd[g]) {
      const bool far = r / scale[g] / median_all > 4.0;
      tail[crowd] += far, ++count[crowd], tail_all += far;
    }
  const double tail_share_all = static_cast<double>(tail_all) / z.size();
  double* crowd_probs[3] = {&p.outlier_prob, &p.outlier_prob_overlap_1, &p.outlier_prob_overlap_2};
  for (int c = 0; c < 3; ++c)
    *crowd_probs[c] =
        count[c] >= 50 && tail_share_all > 0
            ? std::min(1.0, best_q * (static_cast<double>(tail[c]) / count[c]) / tail_share_all)
            : best_q;
  p.outlier_sigma_scale = best_k;
  p.sigma_height_frac = median_all / mixture_quantile(0.5, best_q, best_k);
  p.sigma_min_px = 0.7;
  for (int g = 0; g < kGroups; ++g) *visible_scales(p)[g] = scale[g];
  p.offset_head_frac = offset[0], p.offset_shoulders_frac = offset[1];
  p.offset_elbows_frac = offset[2], p.offset_wrists_frac = offset[3];
  p.offset_hips_frac = offset[4], p.offset_knees_frac = offset[5];
  p.offset_ankles_frac = offset[6];
  // Occluded joints: per group, their radii over what the visible model gives the group.
  for (int g = 0; g < kGroups; ++g)
    *occluded_scales(p)[g] = r_occluded[g].size() >= 10
                                 ? std::max(1.0, median_of(r_occluded[g]) / (scale[g] * median_all))
                                 : 2.0;
}

void fit_drops(const std::vector<PersonSample>& samples, DetectorParams& p) {
  int visible = 0, visible_dropped = 0, occluded = 0, occluded_dropped = 0;
  for (const PersonSample& s : samples) {
    if (!s.detection) continue;
    for (int j = 0; j < kNumCocoJoints; ++j) {
      const int vis = s.truth->keypoints[j].vis;
      const bool dropped = s.detection->keypoints[j].conf <= 0;
      if (vis == kVisible) ++visible, visible_dropped += dropped;
      if (vis == kOccluded) ++occluded, occluded_dropped += dropped;
    }
  }
  p.visible_drop_prob = visible ? static_cast<double>(visible_dropped) / visible : 0.0;
  p.occluded_drop_prob = occluded ? static_cast<double>(occluded_dropped) / occluded : 0.0;
}

// Recall features of a person: recall_probability's terms in DetectorParams order.
constexpr int kRecallTerms = 12;
using RecallVector = Eigen::Matrix<double, kRecallTerms, 1>;
RecallVector recall_features(const PersonViewContext& c) {
  const double l = std::log(std::max(1.0, c.visible_height_px) / 100.0);
  const double h = c.visible_height_px, v = c.visible_fraction;
  RecallVector x;
  x << 1.0, l, h < 50 ? 1.0 : 0.0, h >= 50 && h < 100 ? 1.0 : 0.0, v - 1.0, v < 0.25 ? 1.0 : 0.0,
      v >= 0.25 && v < 0.5 ? 1.0 : 0.0, v >= 0.5 && v < 0.75 ? 1.0 : 0.0, l * (v - 1.0),
      c.overlapping_people == 1 ? 1.0 : 0.0, c.overlapping_people >= 2 ? 1.0 : 0.0,
      c.truncated ? 1.0 : 0.0;
  return x;
}

// Logistic regression by Newton's method with a small ridge (separable buckets stay finite).
void fit_recall(const std::vector<PersonSample>& samples, DetectorParams& p) {
  RecallVector w = RecallVector::Zero();
  int n = 0;
  for (int iter = 0; iter < 50; ++iter) {
    Eigen::Matrix<double, kRecallTerms, kRecallTerms> hessian =
        1e-3 * Eigen::Matrix<double, kRecallTerms, kRecallTerms>::Identity();
    RecallVector gradient = -1e-3 * w;
    n = 0;
    for (const PersonSample& s : samples) {
      if (s.context.visible_height_px < p.min_box_height_px || s.context.visible_height_px <= 0)
        continue;
      const RecallVector x = recall_features(s.context);
      const double prob = 1.0 / (1.0 + std::exp(-w.dot(x)));
      gradient += ((s.detection ? 1.0 : 0.0) - prob) * x;
      hessian += prob * (1.0 - prob) * x * x.transpose();
      ++n;
    }
    const RecallVector step = hessian.ldlt().solve(gradient);
    w += step;
    if (step.norm() < 1e-9) break;
  }
  if (n < 50)
    throw InputError("calibration", "frames", "fewer than 50 detectable people to fit on");
  p.recall_model = 1;
  double* terms[kRecallTerms] = {
      &p.recall_bias,          &p.recall_log_height,    &p.recall_height_lt50,
      &p.recall_height_50_100, &p.recall_visible,       &p.recall_visible_lt25,
      &p.recall_visible_25_50, &p.recall_visible_50_75, &p.recall_log_height_visible,
      &p.recall_overlap_1,     &p.recall_overlap_2,     &p.recall_truncated};
  for (int i = 0; i < kRecallTerms; ++i) *terms[i] = w[i];
}

// CDF of |z| when z is N(0, 1) with probability 1 - q and N(0, k^2) with q.
double abs_mixture_cdf(double z, double q, double k) {
  return (1.0 - q) * std::erf(z / std::sqrt(2.0)) + q * std::erf(z / (k * std::sqrt(2.0)));
}

// Box error around the visible box (box_from_keypoints = 0): each edge's outward move over
// the visible box height, for matched people, leaving out edges on the image border (the
// simulation keeps those). Offsets and core sds are the medians and MADs of the people >= 90 %
// visible; the sds' growth with the hidden fraction comes from the others' MADs by hidden-
// fraction bin; the heavy tail matches the 95th and 99th percentiles of the standardised moves.
void fit_box(const std::vector<PersonSample>& samples, DetectorParams& p) {
  struct EdgeMove {
    int group;  // 0 left/right, 1 top, 2 bottom
    double move, hidden;
  };
  std::vector<EdgeMove> moves;
  for (const PersonSample& s : samples) {
    if (!s.detection) continue;
    const Box& v = s.context.visible_box;
    const double h = v[3] - v[1];
    if (!(h >= 20.0) || !(v[2] > v[0])) continue;
    const PinholeCamera& camera = s.camera->camera;
    const double border[4] = {0.0, 0.0, double(camera.width), double(camera.height)};
    const double hidden = s.context.has_visible_fraction
                              ? 1.0 - std::clamp(s.context.visible_fraction, 0.0, 1.0)
                              : 0.0;
    for (int e = 0; e < 4; ++e) {
      if (std::abs(v[e] - border[e]) < 0.5) continue;
      const double d = s.detection->bbox[e] - v[e];
      moves.push_back({e == 0 || e == 2 ? 0 : e == 1 ? 1 : 2, (e < 2 ? -d : d) / h, hidden});
    }
  }
  std::array<std::vector<double>, 3> clean;
  for (const EdgeMove& m : moves)
    if (m.hidden <= 0.1) clean[m.group].push_back(m.move);
  for (const auto& c : clean)
    if (c.size() < 50)
      throw InputError("calibration", "frames",
                       "fewer than 50 box edges of visible people to fit on");
  std::array<double, 3> offset, sigma;
  for (int g = 0; g < 3; ++g) {
    offset[g] = median_of(clean[g]);
    std::vector<double> dev;
    for (double m : clean[g]) dev.push_back(std::abs(m - offset[g]));
    sigma[g] = std::max(1e-4, 1.4826 * median_of(dev));
  }
  // Growth with occlusion: robust scale by hidden-fraction bin, a line through 1 at 0.
  const double bins[] = {0.1, 0.3, 0.5, 0.7, 1.01};
  double num = 0.0, den = 0.0;
  for (int b = 0; b + 1 < 5; ++b) {
    std::vector<double> z, hidden;
    for (const EdgeMove& m : moves)
      if (m.hidden > bins[b] && m.hidden <= bins[b + 1]) {
        z.push_back(std::abs(m.move - offset[m.group]) / sigma[m.group]);
        hidden.push_back(m.hidden);
      }
    if (z.size() < 30) continue;
    const double scale = median_of(z) / 0.6745, x = median_of(hidden);
    num += z.size() * x * (scale - 1.0);
    den += z.size() * x * x;
  }
  const double occluded_scale = den > 0 ? std::clamp(num / den, 0.0, 10.0) : 0.0;
  std::vector<double> z;
  for (const EdgeMove& m : moves)
    z.push_back(std::abs(m.move - offset[m.group]) /
                (sigma[m.group] * (1.0 + occluded_scale * m.hidden)));
  const double z95 = quantile_of(z, 0.95), z99 = quantile_of(z, 0.99);
  double best_q = 0.0, best_k = 1.0, best = 1e300;
  for (int qi = 0; qi <= 150; ++qi)
    for (int ki = 0; ki <= 280; ++ki) {
      const double q = 0.002 * qi, k = 1.0 + 0.05 * ki;
      const double e95 = abs_mixture_cdf(z95, q, k) - 0.95, e99 = abs_mixture_cdf(z99, q, k) - 0.99;
      const double err = e95 * e95 + 4.0 * e99 * e99;
      if (err < best) best = err, best_q = q, best_k = k;
    }
  // The MAD measured the mixture; the core's sd is smaller by the mixture's median |z|.
  double lo = 0.0, hi = 10.0;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (abs_mixture_cdf(mid, best_q, best_k) < 0.5 ? lo : hi) = mid;
  }
  const double core = 0.6745 / (0.5 * (lo + hi));
  p.box_from_keypoints = 0;
  p.box_offset_x_frac = offset[0], p.box_offset_top_frac = offset[1];
  p.box_offset_bottom_frac = offset[2];
  p.box_sigma_x_frac = sigma[0] * core, p.box_sigma_top_frac = sigma[1] * core;
  p.box_sigma_bottom_frac = sigma[2] * core;
  p.box_sigma_occluded_scale = occluded_scale;
  p.box_outlier_prob = best_q, p.box_outlier_sigma_scale = best_k;
}

DetectionStatistics simulate(const std::vector<FrameAnnotation>& frames, const DetectorParams& p,
                             uint64_t seed) {
  const DatasetDetections sim = simulate_dataset_detections(frames, p, seed);
  return detection_statistics(frames, sim.detections, sim.ids, "simulated");
}

// Median error of detected occluded joints in person heights, by crowd class (alone, one,
// two or more other people on the box).
std::array<double, 3> occluded_error_by_crowd(const std::vector<PersonSample>& samples) {
  std::array<std::vector<double>, 3> e;
  for_each_detected_joint(
      samples, false,
      [&](const PersonSample& s, int, const Keypoint& t, const DetectedKeypoint& k, double h) {
        if (t.vis == kOccluded)
          e[std::min(s.context.overlapping_people, 2)].push_back(std::hypot(k.u - t.u, k.v - t.v) /
                                                                 h);
      });
  std::array<double, 3> out{};
  for (int c = 0; c < 3; ++c) out[c] = e[c].size() >= 20 ? median_of(e[c]) : 0.0;
  return out;
}

double rate_or(const RateCount& r, double fallback) {
  return r.total ? static_cast<double>(r.hits) / r.total : fallback;
}

// The sets as one: set i's frame f becomes frame f + i * kSetStride (the simulation's
// streams are keyed by frame, so the sets' frames stay apart).
constexpr int kSetStride = 10'000'000;

DetectorFitSet merged(std::vector<DetectorFitSet> sets) {
  DetectorFitSet all;
  for (size_t i = 0; i < sets.size(); ++i) {
    const int shift = static_cast<int>(i) * kSetStride;
    for (FrameAnnotation& f : sets[i].frames) {
      CSRD_CHECK(f.frame >= 0 && f.frame < kSetStride, "frame number out of range");
      f.frame += shift;
      all.frames.push_back(std::move(f));
    }
    for (auto& [number, fd] : sets[i].detections.frames) {
      fd.frame += shift;
      all.detections.frames.emplace(number + shift, std::move(fd));
    }
    for (auto& [number, fid] : sets[i].ids.frames) {
      fid.frame += shift;
      all.ids.frames.emplace(number + shift, std::move(fid));
    }
  }
  return all;
}

}  // namespace

DetectorCalibration calibrate_detector(std::vector<DetectorFitSet> sets,
                                       const DetectorCalibrationOptions& options) {
  const DetectorFitSet all = merged(std::move(sets));
  const std::vector<FrameAnnotation>& frames = all.frames;
  const DetectionSet& detections = all.detections;
  const DetectionIdSet& ids = all.ids;
  const std::vector<PersonSample> samples = person_samples(frames, detections, ids);
  DetectorParams p = detector_params_for_model("pifpaf", "calibration");
  p.model = options.model_name;
  // The recall model decides who is found; the hard cuts stay only where nobody is.
  p.min_box_height_px = 0.0;
  p.min_visible_fraction = 0.0;
  p.min_visible_joints = 0;
  p.miss_prob = 0.0;
  p.min_detected_joints = 1;
  p.instance_threshold = 0.0;
  fit_keypoint_noise(samples, p);
  fit_drops(samples, p);
  fit_recall(samples, p);
  fit_box(samples, p);

  const DetectionStatistics real = detection_statistics(frames, detections, ids, "real");
  const double real_recall = rate_or(real.recall, 0.5);
  const int detected_real = real.recall.hits;
  p.duplicate_prob =
      detected_real ? std::min(1.0, static_cast<double>(real.duplicates) / detected_real) : 0.0;
  p.false_positives_per_image =
      real.images ? static_cast<double>(real.false_positives - real.duplicates) / real.images : 0.0;
  // Swaps: what noise alone makes look swapped, taken out of the measured rate.
  p.swap_prob_front = p.swap_prob_side = p.swap_prob_back = 0.0;
  {
    const DetectionStatistics noise = simulate(frames, p, options.seed);
    double* probs[kNumFacings] = {&p.swap_prob_front, &p.swap_prob_side, &p.swap_prob_back};
    for (int f = 0; f < kNumFacings; ++f) {
      const double r = rate_or(real.swapped_by_facing[f], 0.0);
      const double n = rate_or(noise.swapped_by_facing[f], 0.0);
      *probs[f] = std::clamp((r - n) / std::max(0.1, 1.0 - 2.0 * n), 0.0, 0.5);
    }
  }
  // Corrections by what the whole simulation does on the same frames.
  DetectionStatistics sim;
  const std::array<double, 3> real_occluded = occluded_error_by_crowd(samples);
  for (int round = 0; round < options.correction_rounds; ++round) {
    const DatasetDetections sim_detections = simulate_dataset_detections(frames, p, options.seed);
    sim = detection_statistics(frames, sim_detections.detections, sim_detections.ids, "simulated");
    // Occluded joints in crowds: the classes' errors relative to people alone, as measured.
    const std::array<double, 3> sim_occluded = occluded_error_by_crowd(
        person_samples(frames, sim_detections.detections, sim_detections.ids));
    double* crowd_scales[2] = {&p.occluded_scale_overlap_1, &p.occluded_scale_overlap_2};
    for (int c = 1; c < 3; ++c)
      if (real_occluded[0] > 0 && sim_occluded[0] > 0 && real_occluded[c] > 0 &&
          sim_occluded[c] > 0)
        *crowd_scales[c - 1] =
            std::clamp(*crowd_scales[c - 1] * (real_occluded[c] / real_occluded[0]) /
                           (sim_occluded[c] / sim_occluded[0]),
                       1.0, 10.0);
    p.recall_bias += logit(real_recall) - logit(rate_or(sim.recall, 0.5));
    double* probs[kNumFacings] = {&p.swap_prob_front, &p.swap_prob_side, &p.swap_prob_back};
    for (int f = 0; f < kNumFacings; ++f)
      *probs[f] = std::clamp(*probs[f] + rate_or(real.swapped_by_facing[f], 0.0) -
                                 rate_or(sim.swapped_by_facing[f], 0.0),
                             0.0, 0.5);
    // Pixel statistics: each group's median and the visible joints' p90 scaled to the
    // real ones (the noise does not scale exactly with height, as the first fit assumes).
    const auto groups = joint_groups();
    for (int g = 0; g < kGroups; ++g) {
      const auto& r = real.joint_error_px.at(groups[g].first);
      const auto& m = sim.joint_error_px.at(groups[g].first);
      if (r.visible.count >= 10 && m.visible.median > 0)
        *visible_scales(p)[g] *= r.visible.median / m.visible.median;
      if (r.occluded.count >= 10 && m.occluded.median > 0)
        *occluded_scales(p)[g] *= r.occluded.median / m.occluded.median;
    }
    if (real.joint_error_visible_px.count >= 50 && sim.joint_error_visible_px.p90 > 0)
      p.outlier_sigma_scale = std::clamp(
          p.outlier_sigma_scale * real.joint_error_visible_px.p90 / sim.joint_error_visible_px.p90,
          1.0, 50.0);
    const double sim_dup =
        sim.recall.hits ? static_cast<double>(sim.duplicates) / sim.recall.hits : 0;
    const double real_dup =
        detected_real ? static_cast<double>(real.duplicates) / detected_real : 0;
    if (sim_dup > 0) p.duplicate_prob = std::clamp(p.duplicate_prob * real_dup / sim_dup, 0.0, 1.0);
  }
  sim = simulate(frames, p, options.seed);
  validate_detector_params(p, "calibration");

  DetectorCalibration out;
  out.params = p;
  Json fitted;
  fitted["frames"] = real.frames;
  fitted["images"] = real.images;
  fitted["people"] = real.people;
  fitted["detections"] = real.detections;
  fitted["matched_people"] = real.recall.hits;
  out.file["format"] = "csrd-detector-calibration 1";
  out.file["params"] = detector_params_json(p);
  out.file["fitted_on"] = fitted;
  out.file["train_statistics"] = {{"real", to_json(real)}, {"simulated", to_json(sim)}};
  out.real = real;
  out.simulated = sim;
  out.simulated.name = "simulated (" + options.model_name + ")";
  return out;
}

}  // namespace csrd
