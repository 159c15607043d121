// The joints a csrd human needs, named as Mixamo names them. A user's own rigged
// humanoid works when its skin has these joints (with or without the "mixamorig:"
// prefix); extra joints (fingers, toe ends, twist bones) just follow their parents.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace csrd {

constexpr int kNumMixamoJoints = 23;
enum MixamoJoint : int {
  kMxHips = 0,
  kMxSpine,
  kMxSpine1,
  kMxSpine2,
  kMxNeck,
  kMxHead,
  kMxHeadTopEnd,
  kMxLeftShoulder,
  kMxLeftArm,
  kMxLeftForeArm,
  kMxLeftHand,
  kMxRightShoulder,
  kMxRightArm,
  kMxRightForeArm,
  kMxRightHand,
  kMxLeftUpLeg,
  kMxLeftLeg,
  kMxLeftFoot,
  kMxLeftToeBase,
  kMxRightUpLeg,
  kMxRightLeg,
  kMxRightFoot,
  kMxRightToeBase,
};

// Names without the prefix ("Hips", "LeftForeArm", ...), in MixamoJoint order.
const std::array<std::string_view, kNumMixamoJoints>& mixamo_joint_names();
// Parent of each joint in the Mixamo hierarchy (-1 for Hips).
const std::array<int, kNumMixamoJoints>& mixamo_joint_parents();
constexpr std::string_view kMixamoPrefix = "mixamorig:";
// "mixamorig:LeftArm", "mixamorig1:LeftArm", "LeftArm" -> "LeftArm"; also strips any
// "<namespace>:" or "<armature>|" part that exporters add.
std::string strip_joint_prefix(std::string_view name);
std::optional<MixamoJoint> mixamo_joint_from_name(std::string_view name);

}  // namespace csrd
