#include "core/coco.h"

namespace csrd {

const std::array<std::string_view, kNumCocoJoints>& coco_joint_names() {
  static const std::array<std::string_view, kNumCocoJoints> names = {
      "nose",           "left_eye",   "right_eye",   "left_ear",   "right_ear",   "left_shoulder",
      "right_shoulder", "left_elbow", "right_elbow", "left_wrist", "right_wrist", "left_hip",
      "right_hip",      "left_knee",  "right_knee",  "left_ankle", "right_ankle"};
  return names;
}

const std::array<std::pair<int, int>, 19>& coco_skeleton_1based() {
  static const std::array<std::pair<int, int>, 19> edges = {{{16, 14},
                                                             {14, 12},
                                                             {17, 15},
                                                             {15, 13},
                                                             {12, 13},
                                                             {6, 12},
                                                             {7, 13},
                                                             {6, 7},
                                                             {6, 8},
                                                             {7, 9},
                                                             {8, 10},
                                                             {9, 11},
                                                             {2, 3},
                                                             {1, 2},
                                                             {1, 3},
                                                             {2, 4},
                                                             {3, 5},
                                                             {4, 6},
                                                             {5, 7}}};
  return edges;
}

}  // namespace csrd
