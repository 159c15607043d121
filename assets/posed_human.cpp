#include "assets/posed_human.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace csrd {

namespace {

Mat3 rot_y(double deg) {
  return Eigen::AngleAxisd(deg_to_rad(deg), Vec3::UnitY()).toRotationMatrix();
}
Mat3 rot_z(double deg) {
  return Eigen::AngleAxisd(deg_to_rad(deg), Vec3::UnitZ()).toRotationMatrix();
}
Mat3 rotation_between(const Vec3& from, const Vec3& to) {
  return Eigen::Quaterniond::FromTwoVectors(from, to).toRotationMatrix();
}

// The scale of a body shape: height uniformly, build as width (y) and a little depth.
Vec3 shape_scale(const HumanModel& model, const BodyShape& shape) {
  CSRD_CHECK(model.rest_height_m() > 0, "model without height");
  const double s = std::clamp(shape.height_m, 1.0, 2.3) / model.rest_height_m();
  const double b = std::clamp(shape.build, -1.0, 1.0);
  return Vec3(s * (1.0 + 0.06 * b), s * (1.0 + 0.12 * b), s);
}

struct JointFrames {
  std::vector<Vec3> rest;  // scaled rest positions
  std::vector<Mat3> rot;   // posed global rotations
  std::vector<Vec3> pos;   // posed positions
  Vec3 apply(int j, const Vec3& p) const { return rot[j] * (p - rest[j]) + pos[j]; }
};

JointFrames forward_kinematics(const HumanModel& model, const Vec3& scale,
                               const SkeletonPose& pose) {
  const auto& joints = model.joints();
  JointFrames f;
  f.rest.resize(joints.size());
  f.rot.resize(joints.size());
  f.pos.resize(joints.size());
  for (size_t j = 0; j < joints.size(); ++j) {
    f.rest[j] = joints[j].rest_position.cwiseProduct(scale);
    const int p = joints[j].parent;  // parents precede children (loader order)
    if (p < 0) {
      f.rot[j] = pose.local_rotation[j];
      f.pos[j] = f.rest[j];
    } else {
      f.rot[j] = f.rot[p] * pose.local_rotation[j];
      f.pos[j] = f.pos[p] + f.rot[p] * (f.rest[j] - f.rest[p]);
    }
  }
  return f;
}

}  // namespace

SkeletonPose skeleton_pose(const HumanModel& model, const GaitAngles& a) {
  SkeletonPose pose;
  pose.local_rotation.assign(model.joints().size(), Mat3::Identity());
  auto set = [&](MixamoJoint j, const Mat3& r) { pose.local_rotation[model.joint_index(j)] = r; };
  set(kMxHips, rot_z(a.pelvis_yaw_deg));
  set(kMxSpine, rot_y(a.lean_deg) * rot_z(-a.pelvis_yaw_deg));
  // The neck takes part of the turn; the head completes it exactly, so the head frame
  // is yaw-then-pitch of the torso frame.
  const Mat3 neck = rot_z(a.neck_yaw_deg) * rot_y(-a.neck_pitch_deg);
  set(kMxNeck, neck);
  set(kMxHead, neck.transpose() * rot_z(a.head_yaw_deg) * rot_y(-a.head_pitch_deg));
  for (int side = 0; side < 2; ++side) {
    const bool left = side == 0;
    const double sgn = left ? 1.0 : -1.0;
    set(left ? kMxLeftUpLeg : kMxRightUpLeg, rot_y(-a.thigh_flex_deg[side]));
    set(left ? kMxLeftLeg : kMxRightLeg, rot_y(a.knee_flex_deg[side]));
    set(left ? kMxLeftFoot : kMxRightFoot, rot_y(-a.ankle_dorsi_deg[side]));
    // Arms: whatever the rest pose (T, A), first aim the upper arm down with the
    // abduction, then swing it about the body's lateral axis; the forearm is
    // straightened onto the upper arm and flexed about the same axis.
    const MixamoJoint arm = left ? kMxLeftArm : kMxRightArm;
    const MixamoJoint fore = left ? kMxLeftForeArm : kMxRightForeArm;
    const MixamoJoint hand = left ? kMxLeftHand : kMxRightHand;
    const Vec3 d_upper = (model.rest_joint(fore) - model.rest_joint(arm)).normalized();
    const Vec3 d_fore = (model.rest_joint(hand) - model.rest_joint(fore)).normalized();
    const double abd = deg_to_rad(a.shoulder_abd_deg[side]);
    const Vec3 down(0.0, sgn * std::sin(abd), -std::cos(abd));
    const Mat3 aim = rotation_between(d_upper, down);
    set(arm, rot_y(-a.shoulder_flex_deg[side]) * aim);
    const Vec3 fore_target = aim.transpose() * rot_y(-a.elbow_flex_deg[side]) * down;
    set(fore, rotation_between(d_fore, fore_target));
  }
  return pose;
}

std::vector<Eigen::Vector3f> skin_vertices(const HumanModel& model, const BodyShape& shape,
                                           const SkeletonPose& pose) {
  const Vec3 scale = shape_scale(model, shape);
  const JointFrames f = forward_kinematics(model, scale, pose);
  std::vector<Eigen::Vector3f> out(model.num_vertices());
  for (size_t v = 0; v < out.size(); ++v) {
    const Vec3 p = model.positions()[v].cast<double>().cwiseProduct(scale);
    Vec3 q = Vec3::Zero();
    for (int k = 0; k < 4; ++k) {
      const float w = model.skin_weights()[v][k];
      if (w > 0) q += w * f.apply(model.skin_joints()[v][k], p);
    }
    out[v] = q.cast<float>();
  }
  return out;
}

PosedHuman pose_human(const HumanModel& model, const BodyShape& shape, const GaitState& gait,
                      const Appearance& appearance) {
  const Vec3 scale = shape_scale(model, shape);
  const SkeletonPose pose = skeleton_pose(model, gait_angles(gait));
  const JointFrames f = forward_kinematics(model, scale, pose);
  const size_t nv = model.num_vertices();

  // Which triangles this identity shows.
  auto shown = [&](BodyPart part) {
    if (part == BodyPart::kHat) return appearance.has_hat;
    if (part == BodyPart::kBag) return appearance.has_bag;
    if (part == BodyPart::kTrim) return appearance.has_trim;
    return true;
  };
  std::vector<int> remap(nv, -1);
  PosedHuman out;
  TriangleMesh& mesh = out.mesh;
  // Materials: one per body part, plus each kOther surface's own colour.
  auto part_material = [&](BodyPart part) -> const Material& {
    switch (part) {
      case BodyPart::kSkin:
        return appearance.skin;
      case BodyPart::kHair:
        return appearance.hair;
      case BodyPart::kUpper:
        return appearance.upper;
      case BodyPart::kLower:
        return appearance.lower;
      case BodyPart::kShoes:
        return appearance.shoes;
      case BodyPart::kEyes:
        return appearance.eyes;
      case BodyPart::kHat:
        return appearance.hat;
      case BodyPart::kBag:
        return appearance.bag;
      case BodyPart::kTrim:
        return appearance.trim;
      default:
        break;
    }
    CSRD_CHECK(false, "no appearance material for this part");
    return appearance.skin;
  };
  std::vector<uint16_t> surface_material(model.surfaces().size());
  for (size_t s = 0; s < model.surfaces().size(); ++s) {
    const HumanSurface& surf = model.surfaces()[s];
    const Material& m =
        surf.part == BodyPart::kOther ? surf.own_material : part_material(surf.part);
    auto it = std::find(mesh.materials.begin(), mesh.materials.end(), m);
    if (it == mesh.materials.end()) it = mesh.materials.insert(mesh.materials.end(), m);
    surface_material[s] = static_cast<uint16_t>(it - mesh.materials.begin());
  }

  const Eigen::Vector3f inv_scale = scale.cwiseInverse().cast<float>();
  for (size_t t = 0; t < model.num_triangles(); ++t) {
    const uint16_t s = model.triangle_surface()[t];
    if (!shown(model.surfaces()[s].part)) continue;
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = model.indices()[3 * t + k];
      if (remap[v] < 0) {
        remap[v] = static_cast<int>(mesh.positions.size());
        const Vec3 p = model.positions()[v].cast<double>().cwiseProduct(scale);
        const Vec3 n0 = model.normals()[v].cwiseProduct(inv_scale).cast<double>();
        Vec3 q = Vec3::Zero(), n = Vec3::Zero();
        for (int i = 0; i < 4; ++i) {
          const float w = model.skin_weights()[v][i];
          if (w <= 0) continue;
          const int j = model.skin_joints()[v][i];
          q += w * f.apply(j, p);
          n += w * (f.rot[j] * n0);
        }
        mesh.positions.push_back(q.cast<float>());
        mesh.normals.push_back((n.norm() > 1e-12 ? n.normalized() : Vec3::UnitZ()).cast<float>());
        mesh.uvs.push_back(model.uvs()[v]);
      }
      mesh.indices.push_back(static_cast<uint32_t>(remap[v]));
    }
    mesh.triangle_material.push_back(surface_material[s]);
    out.triangle_joint.push_back(model.triangle_joint()[t]);
  }

  // Stand on the ground: the lowest point of the body (the stance foot) at z = 0, which
  // also gives the pelvis its bob while walking.
  float min_z = std::numeric_limits<float>::max();
  for (const auto& p : mesh.positions) min_z = std::min(min_z, p.z());
  if (mesh.positions.empty()) min_z = 0;
  const Vec3 lift(0, 0, -static_cast<double>(min_z));
  for (auto& p : mesh.positions) p += lift.cast<float>();

  const double uniform = scale.z();
  for (int c = 0; c < kNumCocoJoints; ++c) {
    const CocoJointAnchor& a = model.coco_anchors()[c];
    out.coco_joints[c] = f.apply(a.joint, a.rest_position.cwiseProduct(scale)) + lift;
    out.joint_surface_depth_m[c] = a.surface_depth_m * uniform;
    out.joint_covering_joints[c] = a.covering_joints;
    out.joint_local_radius_m[c] = a.local_radius_m * uniform;
  }
  const int head = model.joint_index(kMxHead);
  out.body_from_head = Rigid3::Identity();
  out.body_from_head.linear() = f.rot[head];
  out.body_from_head.translation() = f.pos[head] + lift;
  const Vec3 eyes_mid = 0.5 * (out.coco_joints[kLeftEye] + out.coco_joints[kRightEye]);
  out.eye_point = eyes_mid + 0.02 * f.rot[head].col(0);
  if (gait.walking) {
    const Vec3 hips = f.pos[model.joint_index(kMxHips)];
    out.ground_point = Vec3(hips.x(), hips.y(), 0.0);
  } else {
    const Vec3 mid = 0.5 * (out.coco_joints[kLeftAnkle] + out.coco_joints[kRightAnkle]);
    out.ground_point = Vec3(mid.x(), mid.y(), 0.0);
  }
  double r2 = 0.0;
  for (const auto& p : mesh.positions) {
    r2 = std::max(r2, (p.cast<double>().head<2>() - out.ground_point.head<2>()).squaredNorm());
  }
  out.footprint_radius_m = std::sqrt(r2);
  return out;
}

}  // namespace csrd
