// The COCO-17 keypoint set: names in COCO order and the 1-based skeleton of COCO's
// person category.
#pragma once

#include <array>
#include <string_view>
#include <utility>

namespace csrd {

constexpr int kNumCocoJoints = 17;
enum CocoJoint : int {
  kNose = 0,
  kLeftEye,
  kRightEye,
  kLeftEar,
  kRightEar,
  kLeftShoulder,
  kRightShoulder,
  kLeftElbow,
  kRightElbow,
  kLeftWrist,
  kRightWrist,
  kLeftHip,
  kRightHip,
  kLeftKnee,
  kRightKnee,
  kLeftAnkle,
  kRightAnkle,
};
const std::array<std::string_view, kNumCocoJoints>& coco_joint_names();
// COCO's skeleton edges, 1-based as in the COCO categories entry.
const std::array<std::pair<int, int>, 19>& coco_skeleton_1based();

// The same joint on the other side of the body (the nose maps to itself): COCO numbers
// every left joint odd and its right partner one higher.
constexpr int mirror_coco_joint(int joint) {
  return joint == kNose ? kNose : (joint % 2 == 1 ? joint + 1 : joint - 1);
}

// COCO visibility flags.
enum CocoVisibility : int { kOutsideImage = 0, kOccluded = 1, kVisible = 2 };

}  // namespace csrd
