#include "assets/coco_joint_map.h"

#include <gtest/gtest.h>

#include "assets/posed_human.h"

namespace csrd {
namespace {

class CocoJoints : public ::testing::TestWithParam<int> {
 protected:
  static const std::vector<HumanModel>& models() {
    static const std::vector<HumanModel> m = load_shipped_humans();
    return m;
  }
};

TEST_P(CocoJoints, PlacementAtRest) {
  const HumanModel& m = models()[GetParam()];
  const PosedHuman p = pose_human(m, BodyShape{1.75, 0.0}, GaitState{},
                                  AppearanceModel(AppearanceConfig{}).appearance(0));
  const auto& j = p.coco_joints;
  // COCO left = the person's left = +y.
  for (int c = kLeftEye; c < kNumCocoJoints; c += 2) {
    EXPECT_GT(j[c].y(), 0.01) << coco_joint_names()[c];
    EXPECT_LT(j[c + 1].y(), -0.01) << coco_joint_names()[c + 1];
  }
  EXPECT_NEAR(j[kNose].y(), 0.0, 0.005);
  // Face: nose in front of the eyes, eyes in front of the ears; eyes above the nose.
  EXPECT_GT(j[kNose].x(), j[kLeftEye].x());
  EXPECT_GT(j[kLeftEye].x(), j[kLeftEar].x() + 0.05);
  EXPECT_GT(j[kLeftEye].z(), j[kNose].z() + 0.015);
  EXPECT_GT(j[kLeftEye].z(), j[kLeftEar].z());
  EXPECT_NEAR(j[kLeftEye].y() - j[kRightEye].y(), 0.064, 0.02);  // interpupillary distance
  EXPECT_NEAR(j[kLeftEar].y() - j[kRightEar].y(), 0.16, 0.04);
  // Heights: ankles near the ground < knees < hips < wrists? no: wrists hang by the hips.
  for (int side = 0; side < 2; ++side) {
    EXPECT_LT(j[kLeftAnkle + side].z(), 0.13);
    EXPECT_LT(j[kLeftAnkle + side].z(), j[kLeftKnee + side].z());
    EXPECT_LT(j[kLeftKnee + side].z(), j[kLeftHip + side].z());
    EXPECT_LT(j[kLeftHip + side].z(), j[kLeftShoulder + side].z());
    EXPECT_LT(j[kLeftWrist + side].z(), j[kLeftElbow + side].z());
    EXPECT_LT(j[kLeftElbow + side].z(), j[kLeftShoulder + side].z());
    EXPECT_LT(j[kLeftShoulder + side].z(), j[kLeftEar + side].z());
  }
  EXPECT_NEAR(j[kLeftKnee].z(), 0.5, 0.06);
  EXPECT_NEAR(j[kLeftShoulder].z(), 1.44, 0.06);
  EXPECT_NEAR(j[kLeftEye].z(), 1.64, 0.04);
  // Face points are on the surface, body joints inside it.
  for (int c = 0; c <= kRightEar; ++c) EXPECT_LT(p.joint_surface_depth_m[c], 0.01) << c;
  for (int c = kLeftShoulder; c < kNumCocoJoints; ++c) {
    // Wrists sit where the flat hand begins, so they are shallow.
    const double min_depth = (c == kLeftWrist || c == kRightWrist) ? 0.005 : 0.015;
    EXPECT_GT(p.joint_surface_depth_m[c], min_depth) << coco_joint_names()[c];
    EXPECT_LT(p.joint_surface_depth_m[c], 0.12) << coco_joint_names()[c];
  }
}

TEST_P(CocoJoints, FacePointsFollowTheHead) {
  const HumanModel& m = models()[GetParam()];
  GaitState g;
  g.head_yaw_deg = 60;
  const PosedHuman p =
      pose_human(m, BodyShape{}, g, AppearanceModel(AppearanceConfig{}).appearance(0));
  const Vec3 local = p.body_from_head.inverse() * p.coco_joints[kNose];
  const PosedHuman rest =
      pose_human(m, BodyShape{}, GaitState{}, AppearanceModel(AppearanceConfig{}).appearance(0));
  const Vec3 rest_local = rest.body_from_head.inverse() * rest.coco_joints[kNose];
  EXPECT_LT((local - rest_local).norm(), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(ShippedHumans, CocoJoints, ::testing::Range(0, 4));

TEST(CocoJointMap, SourceJoints) {
  EXPECT_EQ(coco_source_joint(kLeftShoulder), kMxLeftArm);
  EXPECT_EQ(coco_source_joint(kRightElbow), kMxRightForeArm);
  EXPECT_EQ(coco_source_joint(kLeftWrist), kMxLeftHand);
  EXPECT_EQ(coco_source_joint(kRightHip), kMxRightUpLeg);
  EXPECT_EQ(coco_source_joint(kLeftKnee), kMxLeftLeg);
  EXPECT_EQ(coco_source_joint(kRightAnkle), kMxRightFoot);
  EXPECT_EQ(coco_source_joint(kNose), kMxHead);
  EXPECT_TRUE(coco_is_face_point(kRightEar));
  EXPECT_FALSE(coco_is_face_point(kLeftShoulder));
}

}  // namespace
}  // namespace csrd
