#include "assets/mixamo_skeleton.h"

namespace csrd {

const std::array<std::string_view, kNumMixamoJoints>& mixamo_joint_names() {
  static const std::array<std::string_view, kNumMixamoJoints> names = {
      "Hips",        "Spine",        "Spine1",    "Spine2",      "Neck",        "Head",
      "HeadTop_End", "LeftShoulder", "LeftArm",   "LeftForeArm", "LeftHand",    "RightShoulder",
      "RightArm",    "RightForeArm", "RightHand", "LeftUpLeg",   "LeftLeg",     "LeftFoot",
      "LeftToeBase", "RightUpLeg",   "RightLeg",  "RightFoot",   "RightToeBase"};
  return names;
}

const std::array<int, kNumMixamoJoints>& mixamo_joint_parents() {
  static const std::array<int, kNumMixamoJoints> parents = {-1,
                                                            kMxHips,
                                                            kMxSpine,
                                                            kMxSpine1,
                                                            kMxSpine2,
                                                            kMxNeck,
                                                            kMxHead,
                                                            kMxSpine2,
                                                            kMxLeftShoulder,
                                                            kMxLeftArm,
                                                            kMxLeftForeArm,
                                                            kMxSpine2,
                                                            kMxRightShoulder,
                                                            kMxRightArm,
                                                            kMxRightForeArm,
                                                            kMxHips,
                                                            kMxLeftUpLeg,
                                                            kMxLeftLeg,
                                                            kMxLeftFoot,
                                                            kMxHips,
                                                            kMxRightUpLeg,
                                                            kMxRightLeg,
                                                            kMxRightFoot};
  return parents;
}

std::string strip_joint_prefix(std::string_view name) {
  const size_t colon = name.rfind(':');
  if (colon != std::string_view::npos) name.remove_prefix(colon + 1);
  const size_t bar = name.rfind('|');
  if (bar != std::string_view::npos) name.remove_prefix(bar + 1);
  return std::string(name);
}

std::optional<MixamoJoint> mixamo_joint_from_name(std::string_view name) {
  const std::string bare = strip_joint_prefix(name);
  const auto& names = mixamo_joint_names();
  for (int j = 0; j < kNumMixamoJoints; ++j) {
    if (bare == names[j]) return static_cast<MixamoJoint>(j);
  }
  return std::nullopt;
}

}  // namespace csrd
