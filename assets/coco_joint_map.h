// The COCO-17 keypoints on a Mixamo skeleton, defined once: shoulders = Left/RightArm,
// elbows = ForeArm, wrists = Hand, hips = UpLeg, knees = Leg, ankles = Foot; nose, eyes
// and ears are points on the face surface found from the Head joint frame (offsets
// scaled with the head size) and ride rigidly with the Head joint. COCO left is the
// person's left.
#pragma once

#include <array>
#include <vector>

#include "assets/mixamo_skeleton.h"
#include "core/coco.h"
#include "core/geometry.h"

namespace csrd {

class HumanModel;

struct CocoJointAnchor {
  int joint = 0;                      // index into HumanModel::joints() it rides with
  Vec3 rest_position = Vec3::Zero();  // body frame, rest pose
  double surface_depth_m = 0.0;       // distance to the nearest surface at rest
  // What a camera sees when it sees this keypoint (annotate.h): the skin of these joints
  // (the keypoint's own, its parent and grandparent, its children; HumanModel::joints()
  // indices, sorted) ...
  std::vector<int> covering_joints;
  // ... no deeper in front of it than this: the body's radius around the keypoint (its
  // thickness in front of and behind it at rest, with a margin for the pose). Face
  // points lie on the skin: a few centimetres.
  double local_radius_m = 0.0;
};
using CocoJointAnchors = std::array<CocoJointAnchor, kNumCocoJoints>;

// The Mixamo joint each COCO keypoint belongs to (face points: kMxHead).
MixamoJoint coco_source_joint(CocoJoint joint);
bool coco_is_face_point(CocoJoint joint);

// Places the anchors on a loaded model's rest mesh (face points by casting rays from
// inside the head to the skin surface; a fixed head-size offset when a ray misses).
CocoJointAnchors compute_coco_anchors(const HumanModel& model);

}  // namespace csrd
