#include "core/geometry.h"

#include <gtest/gtest.h>

#include "core/camera.h"
#include "core/rng.h"

namespace csrd {
namespace {

TEST(WrapDeg, WrapsIntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(wrap_deg(180.0), 180.0);
  EXPECT_DOUBLE_EQ(wrap_deg(-180.0), 180.0);
  EXPECT_DOUBLE_EQ(wrap_deg(190.0), -170.0);
  EXPECT_DOUBLE_EQ(wrap_deg(-721.0), -1.0);
  EXPECT_DOUBLE_EQ(angle_diff_deg(179.0, -179.0), 2.0);
}

TEST(CameraRotation, LevelCameraLooksAlongYaw) {
  const Mat3 r = world_from_cam_rotation(90.0, 0.0, 0.0);
  // Optical axis (cam +z) points along world +y; image right (cam +x) along world +x;
  // image down (cam +y) along world -z.
  EXPECT_NEAR((r.col(2) - Vec3(0, 1, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((r.col(0) - Vec3(1, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((r.col(1) - Vec3(0, 0, -1)).norm(), 0.0, 1e-12);
}

TEST(CameraRotation, NegativePitchLooksDownPositiveRollDropsRightSide) {
  const Mat3 r = world_from_cam_rotation(0.0, -10.0, 0.0);
  EXPECT_LT(r.col(2).z(), 0.0);
  EXPECT_NEAR(r.col(2).z(), std::sin(deg_to_rad(-10.0)), 1e-12);
  const Mat3 rolled = world_from_cam_rotation(0.0, 0.0, 5.0);
  EXPECT_LT(rolled.col(0).z(), 0.0);
}

TEST(CameraRotation, YawPitchRollRoundTrip) {
  Rng rng(7);
  for (int i = 0; i < 200; ++i) {
    const double yaw = rng.uniform(-179.9, 180.0), pitch = rng.uniform(-60, 60),
                 roll = rng.uniform(-30, 30);
    const auto ypr = yaw_pitch_roll_from_world_from_cam(world_from_cam_rotation(yaw, pitch, roll));
    EXPECT_NEAR(angle_diff_deg(ypr.yaw_deg, yaw), 0.0, 1e-9);
    EXPECT_NEAR(ypr.pitch_deg, pitch, 1e-9);
    EXPECT_NEAR(ypr.roll_deg, roll, 1e-9);
  }
}

TEST(EgoFrame, ForwardIsXLeftIsY) {
  const Pose2 ego{Vec2(1, 1), 90.0};  // at (1,1) looking along world +y
  const Vec2 ahead = point_in_ego(ego, Vec2(1, 3));
  EXPECT_NEAR(ahead.x(), 2.0, 1e-12);
  EXPECT_NEAR(ahead.y(), 0.0, 1e-12);
  const Vec2 left = point_in_ego(ego, Vec2(0, 1));  // world -x is the ego's left
  EXPECT_NEAR(left.x(), 0.0, 1e-12);
  EXPECT_NEAR(left.y(), 1.0, 1e-12);
  EXPECT_NEAR(yaw_in_ego_deg(ego, 180.0), 90.0, 1e-12);
}

TEST(PinholeCamera, ProjectsPrincipalRayToImageCentre) {
  PinholeCamera cam;
  cam.width = 1024;
  cam.height = 768;
  cam.K = intrinsics_from_sensor(1024, 768, 5.7, 7.2, 5.4);
  EXPECT_NEAR(cam.K(0, 0), 810.6666667, 1e-6);
  EXPECT_NEAR(cam.K(1, 1), 810.6666667, 1e-6);
  Rigid3 world_from_cam = Rigid3::Identity();
  world_from_cam.linear() = world_from_cam_rotation(30.0, -5.0, 2.0);
  world_from_cam.translation() = Vec3(2, 3, 1.6);
  cam.cam_from_world = world_from_cam.inverse();
  const Vec3 p = Vec3(2, 3, 1.6) + 7.0 * world_from_cam.linear().col(2);
  const Vec3 uvz = cam.project(p);
  EXPECT_NEAR(uvz.x(), 512.0, 1e-9);
  EXPECT_NEAR(uvz.y(), 384.0, 1e-9);
  EXPECT_NEAR(uvz.z(), 7.0, 1e-9);
  const Vec3 d = cam.ray_direction_in_world(100.5, 700.25);
  const Vec3 back = cam.project(Vec3(2, 3, 1.6) + 4.0 * d);
  EXPECT_NEAR(back.x(), 100.5, 1e-9);
  EXPECT_NEAR(back.y(), 700.25, 1e-9);
}

TEST(Rng, StreamsAreReproducibleAndDistinct) {
  Rng a = Rng::stream({42, kFrameStream, 3});
  Rng b = Rng::stream({42, kFrameStream, 3});
  Rng c = Rng::stream({42, kFrameStream, 4});
  for (int i = 0; i < 10; ++i) {
    const uint64_t x = a.next_u64();
    EXPECT_EQ(x, b.next_u64());
    EXPECT_NE(x, c.next_u64());
  }
  // Moments of the uniform and normal draws.
  Rng r(1);
  double sum = 0, sum_sq = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal(1.0, 2.0);
    sum += x;
    sum_sq += x * x;
  }
  const double mean = sum / n, var = sum_sq / n - mean * mean;
  EXPECT_NEAR(mean, 1.0, 0.02);
  EXPECT_NEAR(var, 4.0, 0.06);
}

TEST(Rng, GoldenFirstValues) {
  // Golden values pin the generator: changing them changes every dataset (bump the
  // generator version and record why).
  Rng r(0);
  EXPECT_EQ(r.next_u64(), 0x99ec5f36cb75f2b4ull);
}

}  // namespace
}  // namespace csrd
