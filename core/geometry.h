// Angles, rigid transforms and the frames of the conventions in the README:
// world z up, yaw counter-clockwise from +x in degrees wrapped to (-180, 180],
// cameras with OpenCV axes, ego BEV frames (x forward, y left).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace csrd {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;
using Rigid3 = Eigen::Isometry3d;

constexpr double kPi = 3.14159265358979323846;
inline double deg_to_rad(double deg) { return deg * (kPi / 180.0); }
inline double rad_to_deg(double rad) { return rad * (180.0 / kPi); }

// Wraps to (-180, 180].
double wrap_deg(double angle_deg);
// Absolute wrapped difference in [0, 180].
double angle_diff_deg(double a_deg, double b_deg);

// Rotation of a camera body: forward (optical axis, camera +z) has heading yaw and
// elevation pitch (negative = looking down); roll turns the image about the optical
// axis, positive = the camera's right side goes down.
Mat3 world_from_cam_rotation(double yaw_deg, double pitch_deg, double roll_deg);
struct YawPitchRoll {
  double yaw_deg, pitch_deg, roll_deg;
};
YawPitchRoll yaw_pitch_roll_from_world_from_cam(const Mat3& world_from_cam);

// The ego BEV frame of a camera at ground point (x, y) with heading yaw.
struct Pose2 {
  Vec2 position = Vec2::Zero();
  double yaw_deg = 0.0;
};
// Expresses a ground point / heading given in world in the ego frame of `ego`.
Vec2 point_in_ego(const Pose2& ego_in_world, const Vec2& point_in_world);
double yaw_in_ego_deg(const Pose2& ego_in_world, double yaw_in_world_deg);
Pose2 pose_in_ego(const Pose2& ego_in_world, const Pose2& pose_in_world);

// Unit direction of a heading on the ground plane.
inline Vec2 heading_vector(double yaw_deg) {
  return Vec2(std::cos(deg_to_rad(yaw_deg)), std::sin(deg_to_rad(yaw_deg)));
}

// Rounds to a multiple of `quantum` so files hold short, stable numbers.
double round_to(double value, double quantum);

}  // namespace csrd
