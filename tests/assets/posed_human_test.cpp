#include "assets/posed_human.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace csrd {
namespace {

const std::vector<HumanModel>& models() {
  static const std::vector<HumanModel> m = load_shipped_humans();
  return m;
}

Appearance plain() { return AppearanceModel(AppearanceConfig{}).appearance(0); }

double top_z(const TriangleMesh& mesh) {
  float hi = -1e9f;
  for (const auto& p : mesh.positions) hi = std::max(hi, p.z());
  return hi;
}

TEST(PosedHuman, IdentityPoseReproducesBindMesh) {
  for (const auto& m : models()) {
    SkeletonPose identity;
    identity.local_rotation.assign(m.joints().size(), Mat3::Identity());
    const auto v = skin_vertices(m, BodyShape{m.rest_height_m(), 0.0}, identity);
    ASSERT_EQ(v.size(), m.num_vertices());
    for (size_t i = 0; i < v.size(); ++i) ASSERT_LT((v[i] - m.positions()[i]).norm(), 1e-5);
  }
}

TEST(PosedHuman, RotatingAJointMovesOnlyItsVertices) {
  const HumanModel& m = models()[0];
  SkeletonPose pose;
  pose.local_rotation.assign(m.joints().size(), Mat3::Identity());
  const int fore = m.joint_index(kMxLeftForeArm);
  pose.local_rotation[fore] = Eigen::AngleAxisd(0.6, Vec3::UnitY()).toRotationMatrix();
  // The joint and everything below it in the hierarchy.
  std::vector<bool> moved(m.joints().size(), false);
  for (size_t j = 0; j < m.joints().size(); ++j) {
    moved[j] =
        static_cast<int>(j) == fore || (m.joints()[j].parent >= 0 && moved[m.joints()[j].parent]);
  }
  const BodyShape shape{m.rest_height_m(), 0.0};
  const auto v = skin_vertices(m, shape, pose);
  int moved_count = 0;
  for (size_t i = 0; i < v.size(); ++i) {
    bool weighted = false;
    for (int k = 0; k < 4; ++k) {
      weighted |= m.skin_weights()[i][k] > 0 && moved[m.skin_joints()[i][k]];
    }
    const double d = (v[i] - m.positions()[i]).norm();
    if (!weighted) {
      ASSERT_LT(d, 1e-6) << "vertex " << i;
    } else if (d > 1e-3) {
      ++moved_count;
    }
  }
  EXPECT_GT(moved_count, 100);
}

TEST(PosedHuman, HeightFollowsShape) {
  for (const auto& m : models()) {
    for (double h : {1.50, 1.62, 1.75, 1.95}) {
      for (double build : {-1.0, 0.0, 1.0}) {
        const PosedHuman p = pose_human(m, BodyShape{h, build}, GaitState{}, plain());
        EXPECT_NEAR(top_z(p.mesh) / h, 1.0, 0.02) << m.name() << " " << h;
        GaitState walk;
        walk.walking = true;
        walk.phase = 0.3;
        const PosedHuman w = pose_human(m, BodyShape{h, build}, walk, plain());
        EXPECT_NEAR(top_z(w.mesh) / h, 1.0, 0.03) << m.name() << " walking " << h;
      }
    }
  }
}

TEST(PosedHuman, BuildWidensLaterally) {
  const HumanModel& m = models()[2];
  auto width = [&](double build) {
    const PosedHuman p = pose_human(m, BodyShape{1.75, build}, GaitState{}, plain());
    return p.coco_joints[kLeftHip].y() - p.coco_joints[kRightHip].y();
  };
  EXPECT_LT(width(-1), width(0));
  EXPECT_LT(width(0), width(1));
}

TEST(PosedHuman, WalkingSwapsTheFrontFoot) {
  for (const auto& m : models()) {
    GaitState g;
    g.walking = true;
    g.phase = 0.0;
    const PosedHuman a = pose_human(m, BodyShape{}, g, plain());
    g.phase = 0.5;
    const PosedHuman b = pose_human(m, BodyShape{}, g, plain());
    EXPECT_GT(a.coco_joints[kLeftAnkle].x() - a.coco_joints[kRightAnkle].x(), 0.3) << m.name();
    EXPECT_GT(b.coco_joints[kRightAnkle].x() - b.coco_joints[kLeftAnkle].x(), 0.3) << m.name();
    // Counter-phase arms: the left wrist is behind when the left foot is in front.
    EXPECT_LT(a.coco_joints[kLeftWrist].x(), a.coco_joints[kRightWrist].x());
    // On the ground, pelvis over the ground point.
    float lo = 1e9f;
    for (const auto& p : a.mesh.positions) lo = std::min(lo, p.z());
    EXPECT_NEAR(lo, 0.0, 1e-6);
    EXPECT_NEAR(a.ground_point.z(), 0.0, 1e-12);
    EXPECT_LT(a.ground_point.head<2>().norm(), 0.05);
  }
}

TEST(PosedHuman, PoseIsDeterministicAndStandsUpright) {
  const HumanModel& m = models()[1];
  GaitState g;
  g.phase = 0.37;
  const PosedHuman a = pose_human(m, BodyShape{1.68, 0.2}, g, plain());
  const PosedHuman b = pose_human(m, BodyShape{1.68, 0.2}, g, plain());
  ASSERT_EQ(a.mesh.positions.size(), b.mesh.positions.size());
  for (size_t i = 0; i < a.mesh.positions.size(); ++i)
    ASSERT_EQ(a.mesh.positions[i], b.mesh.positions[i]);
  EXPECT_LT(a.ground_point.norm(), 0.03);
  EXPECT_GT(a.footprint_radius_m, 0.15);
  EXPECT_LT(a.footprint_radius_m, 0.6);
  // Arms hang outside the torso: elbows and wrists wider than the hips.
  for (int side = 0; side < 2; ++side) {
    const double sgn = side == 0 ? 1 : -1;
    EXPECT_GT(sgn * a.coco_joints[kLeftElbow + side].y(),
              sgn * a.coco_joints[kLeftHip + side].y() + 0.08);
    EXPECT_GT(sgn * a.coco_joints[kLeftWrist + side].y(),
              sgn * a.coco_joints[kLeftHip + side].y() + 0.08);
    EXPECT_LT(a.coco_joints[kLeftWrist + side].z(), a.coco_joints[kLeftElbow + side].z() - 0.15);
  }
}

TEST(PosedHuman, HeadFrameAndEyePoint) {
  const HumanModel& m = models()[0];
  GaitState g;
  const PosedHuman rest = pose_human(m, BodyShape{}, g, plain());
  EXPECT_LT((rest.body_from_head.linear() - Mat3::Identity()).norm(), 1e-9);
  // The eye point: just in front of the face at eye height.
  EXPECT_GT(rest.eye_point.x(), rest.coco_joints[kLeftEye].x());
  EXPECT_NEAR(rest.eye_point.z(), rest.coco_joints[kLeftEye].z(), 0.01);
  EXPECT_NEAR(rest.eye_point.y(), 0.0, 0.01);
  EXPECT_GT(rest.eye_point.z(), 1.55);
  g.head_yaw_deg = 45;
  g.head_pitch_deg = 20;
  const PosedHuman turned = pose_human(m, BodyShape{}, g, plain());
  const Vec3 fwd = turned.body_from_head.linear().col(0);
  EXPECT_NEAR(rad_to_deg(std::atan2(fwd.y(), fwd.x())), 45.0, 1.0);
  EXPECT_NEAR(rad_to_deg(std::asin(fwd.z())), 20.0, 1.0);
  EXPECT_GT(turned.coco_joints[kNose].y(), 0.03);  // nose turned to the left
}

TEST(PosedHuman, AccessoriesToggle) {
  const HumanModel& m = models()[0];
  Appearance a = plain();
  a.has_hat = false, a.has_bag = false;
  const size_t bare = pose_human(m, BodyShape{}, GaitState{}, a).mesh.num_triangles();
  a.has_hat = true;
  const PosedHuman hat = pose_human(m, BodyShape{}, GaitState{}, a);
  a.has_bag = true;
  const size_t both = pose_human(m, BodyShape{}, GaitState{}, a).mesh.num_triangles();
  EXPECT_GT(hat.mesh.num_triangles(), bare);
  EXPECT_GT(both, hat.mesh.num_triangles());
  EXPECT_GT(top_z(hat.mesh), 1.75);  // the hat sits on top of the head
  EXPECT_EQ(hat.mesh.triangle_material.size(), hat.mesh.num_triangles());
  EXPECT_NE(std::find(hat.mesh.materials.begin(), hat.mesh.materials.end(), a.hat),
            hat.mesh.materials.end());
}

TEST(PosedHuman, TrimToggles) {
  const HumanModel& m = models()[0];
  Appearance a = plain();
  a.trim = Material{};
  a.trim.albedo = Eigen::Vector3f(0.9f, 0.1f, 0.1f);
  a.has_trim = false;
  const PosedHuman plain_front = pose_human(m, BodyShape{}, GaitState{}, a);
  a.has_trim = true;
  const PosedHuman trimmed = pose_human(m, BodyShape{}, GaitState{}, a);
  EXPECT_GT(trimmed.mesh.num_triangles(), plain_front.mesh.num_triangles());
  auto trim_triangles = [&](const PosedHuman& h) {
    size_t n = 0;
    for (uint16_t m : h.mesh.triangle_material) n += h.mesh.materials[m] == a.trim;
    return n;
  };
  EXPECT_EQ(trim_triangles(plain_front), 0u);
  EXPECT_EQ(trim_triangles(trimmed),
            trimmed.mesh.num_triangles() - plain_front.mesh.num_triangles());
}

}  // namespace
}  // namespace csrd
