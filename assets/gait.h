// The joint angles of a person standing or walking, as a pure function of GaitState.
// Walking follows textbook sagittal gait curves (thigh, knee, foot pitch over the
// cycle) with counter-phase arm swing; standing is relaxed arms down with a little
// deterministic variation taken from `phase`.
#pragma once

#include <array>

namespace csrd {

struct GaitState {
  bool walking = false;
  double phase = 0.0;  // [0, 1): 0 = left heel strike (left foot in front)
  double stride_scale = 1.0;
  double arm_swing_scale = 1.0;
  double head_yaw_deg = 0.0;    // head turn relative to torso, + = left
  double head_pitch_deg = 0.0;  // + = looking up
};

// Angles in degrees; index 0 = left side, 1 = right side.
struct GaitAngles {
  std::array<double, 2> thigh_flex_deg{};           // thigh from vertical, + = forward
  std::array<double, 2> knee_flex_deg{};            // + = shin bends back
  std::array<double, 2> ankle_dorsi_deg{};          // + = toes up relative to the shin
  std::array<double, 2> shoulder_flex_deg{};        // + = arm forward
  std::array<double, 2> shoulder_abd_deg{};         // + = arm away from the body
  std::array<double, 2> elbow_flex_deg{};           // + = forearm forward
  double pelvis_yaw_deg = 0.0;                      // + = turned left; the spine turns it back
  double lean_deg = 0.0;                            // torso forward lean
  double neck_yaw_deg = 0.0, neck_pitch_deg = 0.0;  // the neck's share of the turn
  double head_yaw_deg = 0.0, head_pitch_deg = 0.0;  // head relative to the torso, total
};

GaitAngles gait_angles(const GaitState& gait);

}  // namespace csrd
