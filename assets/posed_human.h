// Posing a HumanModel for one subject: height and build scaling, the gait pose by
// linear-blend skinning, the identity's materials, COCO-17 joints and the head frame.
#pragma once

#include <array>

#include "assets/appearance.h"
#include "assets/gait.h"
#include "assets/human_model.h"
#include "core/coco.h"
#include "core/geometry.h"
#include "core/triangle_mesh.h"

namespace csrd {

struct BodyShape {
  double height_m = 1.75;  // 1.50 .. 1.95
  double build = 0.0;      // -1 slim .. +1 heavy: lateral scale
};

struct PosedHuman {
  TriangleMesh mesh;                             // body frame, materials from the appearance
  std::array<Vec3, kNumCocoJoints> coco_joints;  // body frame
  // How deep each COCO joint sits under the surface (distance to the nearest skin).
  std::array<double, kNumCocoJoints> joint_surface_depth_m;
  // What shows a COCO joint to a camera (CocoJointAnchor): the skin of these joints no
  // deeper than this in front of it.
  std::array<std::vector<int>, kNumCocoJoints> joint_covering_joints;
  std::array<double, kNumCocoJoints> joint_local_radius_m;
  std::vector<uint16_t> triangle_joint;  // per mesh triangle: HumanModel::triangle_joint()
  Rigid3 body_from_head;  // head joint frame after head turn: +x forward of the face, +z up
  Vec3 eye_point;         // between the eyes, ~2 cm in front of the face (head camera centre)
  Vec3 ground_point;      // between the feet at rest, pelvis projected to the ground walking
  double footprint_radius_m = 0.0;  // circle around ground_point holding the body
};

// Rotation of every joint (local, in the parent's rest axes = body axes at rest) and
// the skinning of a pose. Exposed for tests and tools; pose_human() is the usual entry.
struct SkeletonPose {
  std::vector<Mat3> local_rotation;  // one per HumanModel joint
};
SkeletonPose skeleton_pose(const HumanModel& model, const GaitAngles& angles);

// Linear-blend skinning of the rest mesh scaled by `shape`: positions in the body frame
// before the feet are put on the ground. Exposed for tests.
std::vector<Eigen::Vector3f> skin_vertices(const HumanModel& model, const BodyShape& shape,
                                           const SkeletonPose& pose);

// A pure, deterministic function of its inputs.
PosedHuman pose_human(const HumanModel& model, const BodyShape& shape, const GaitState& gait,
                      const Appearance& appearance);

}  // namespace csrd
