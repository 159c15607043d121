#include "core/person_view_context.h"

#include <gtest/gtest.h>

namespace csrd {
namespace {

SubjectAnnotation person_at_origin(double yaw_deg) {
  SubjectAnnotation s;
  s.position = Vec2(0.0, 0.0);
  s.yaw_deg = yaw_deg;
  return s;
}

CameraAnnotation camera_at(double x, double y) {
  CameraAnnotation c;
  c.position = Vec3(x, y, 1.6);
  return c;
}

// Analytic cases: a person heading +x seen from four sides, and a turned person.
TEST(PersonViewContext, FacingDegIsTheHeadingRelativeToTheCamera) {
  const SubjectAnnotation east = person_at_origin(0.0);
  EXPECT_NEAR(facing_deg(east, camera_at(5, 0)), 0.0, 1e-9);               // faces the camera
  EXPECT_NEAR(facing_deg(east, camera_at(0, 5)), -90.0, 1e-9);             // camera on its left
  EXPECT_NEAR(facing_deg(east, camera_at(0, -5)), 90.0, 1e-9);             // camera on its right
  EXPECT_NEAR(std::abs(facing_deg(east, camera_at(-5, 0))), 180.0, 1e-9);  // faces away
  // Turning the person counter-clockwise by 30 deg turns the facing by +30 deg.
  EXPECT_NEAR(facing_deg(person_at_origin(30.0), camera_at(5, 0)), 30.0, 1e-9);
  EXPECT_NEAR(facing_deg(person_at_origin(-170.0), camera_at(3, 3)), 145.0, 1e-9);
}

// The front / side / back buckets are the facing's |angle| < 45, in between, > 135.
TEST(PersonViewContext, FacingBucketsAgreeWithFacingDeg) {
  const CameraAnnotation c = camera_at(4, -2);
  for (int yaw = -179; yaw <= 180; yaw += 7) {
    const SubjectAnnotation s = person_at_origin(yaw);
    const double a = std::abs(facing_deg(s, c));
    const Facing expected = a < 45 ? Facing::kFront : a > 135 ? Facing::kBack : Facing::kSide;
    EXPECT_EQ(facing_of(s, c), expected) << "yaw " << yaw;
  }
}

}  // namespace
}  // namespace csrd
