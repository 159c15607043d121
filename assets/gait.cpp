#include "assets/gait.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "core/geometry.h"

namespace csrd {

namespace {

// Periodic curve through (phase, value) keys with Catmull-Rom smoothing; keys cover
// [0, 1) and wrap.
double periodic_curve(const std::vector<std::pair<double, double>>& keys, double phase) {
  const int n = static_cast<int>(keys.size());
  double p = phase - std::floor(phase);
  int i = n - 1;
  for (int k = 0; k < n; ++k) {
    if (keys[k].first <= p) i = k;
  }
  auto key = [&](int k) {
    const int m = ((k % n) + n) % n;
    const double wraps = std::floor(static_cast<double>(k) / n);
    return std::make_pair(keys[m].first + wraps, keys[m].second);
  };
  const auto k0 = key(i - 1), k1 = key(i), k2 = key(i + 1), k3 = key(i + 2);
  const double t = (p - k1.first) / (k2.first - k1.first);
  const double t2 = t * t, t3 = t2 * t;
  return 0.5 * (2 * k1.second + (-k0.second + k2.second) * t +
                (2 * k0.second - 5 * k1.second + 4 * k2.second - k3.second) * t2 +
                (-k0.second + 3 * k1.second - 3 * k2.second + k3.second) * t3);
}

// Sagittal gait curves for one leg (after Winter's normal-walking data, simplified).
const std::vector<std::pair<double, double>>& thigh_keys() {
  static const std::vector<std::pair<double, double>> k = {
      {0.0, 24}, {0.12, 20}, {0.3, 6}, {0.5, -11}, {0.6, -7}, {0.75, 14}, {0.87, 26}};
  return k;
}
const std::vector<std::pair<double, double>>& knee_keys() {
  static const std::vector<std::pair<double, double>> k = {
      {0.0, 3}, {0.15, 15}, {0.4, 4}, {0.6, 38}, {0.72, 60}, {0.85, 28}, {0.95, 4}};
  return k;
}
// Foot pitch relative to the ground, + = toes up: heel strike, flat in stance, heel
// off and toe off, toes lifted in swing.
const std::vector<std::pair<double, double>>& foot_pitch_keys() {
  static const std::vector<std::pair<double, double>> k = {
      {0.0, 14}, {0.07, 0}, {0.42, 0}, {0.55, -22}, {0.63, -45}, {0.73, -20}, {0.86, 6}};
  return k;
}

}  // namespace

GaitAngles gait_angles(const GaitState& gait) {
  GaitAngles a;
  const double phase = gait.phase - std::floor(gait.phase);
  const double head_yaw = std::clamp(gait.head_yaw_deg, -90.0, 90.0);
  const double head_pitch = std::clamp(gait.head_pitch_deg, -60.0, 60.0);
  a.neck_yaw_deg = 0.4 * head_yaw, a.head_yaw_deg = head_yaw;
  a.neck_pitch_deg = 0.4 * head_pitch, a.head_pitch_deg = head_pitch;
  if (gait.walking) {
    const double s = std::clamp(gait.stride_scale, 0.0, 1.6);
    const double swing = std::clamp(gait.arm_swing_scale, 0.0, 2.0);
    for (int side = 0; side < 2; ++side) {
      const double p = phase + 0.5 * side;
      a.thigh_flex_deg[side] = s * periodic_curve(thigh_keys(), p);
      a.knee_flex_deg[side] = 3.0 + s * (periodic_curve(knee_keys(), p) - 3.0);
      const double shin_deg = a.thigh_flex_deg[side] - a.knee_flex_deg[side];
      a.ankle_dorsi_deg[side] = s * periodic_curve(foot_pitch_keys(), p) - shin_deg;
      // The arm swings with the opposite leg.
      const double arm = -16.0 * swing * std::cos(2.0 * kPi * p);
      a.shoulder_flex_deg[side] = arm + 2.0;
      a.shoulder_abd_deg[side] = 9.0;
      a.elbow_flex_deg[side] = 14.0 + 0.6 * std::max(0.0, arm);
    }
    a.pelvis_yaw_deg = -5.0 * s * std::cos(2.0 * kPi * phase);
    a.lean_deg = 3.0;
  } else {
    // Relaxed stance, varied a little by phase so people in a crowd differ.
    const double w = 2.0 * kPi * phase;
    for (int side = 0; side < 2; ++side) {
      const double sgn = side == 0 ? 1.0 : -1.0;
      a.thigh_flex_deg[side] = 0.0;
      a.knee_flex_deg[side] = 1.0 + 1.5 * (0.5 + 0.5 * std::sin(w + sgn));
      a.ankle_dorsi_deg[side] = a.knee_flex_deg[side];  // keep the sole flat
      a.shoulder_flex_deg[side] = 3.0 * std::sin(2.0 * w + side);
      a.shoulder_abd_deg[side] = 9.0 + 2.5 * std::sin(w + 2.0 * side);
      a.elbow_flex_deg[side] = 10.0 + 10.0 * (0.5 + 0.5 * std::cos(w + 3.0 * side));
    }
  }
  return a;
}

}  // namespace csrd
