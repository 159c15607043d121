#include "core/geometry.h"

#include <cmath>

namespace csrd {

double wrap_deg(double a) {
  double r = std::fmod(a, 360.0);
  if (r <= -180.0) r += 360.0;
  if (r > 180.0) r -= 360.0;
  return r;
}

double angle_diff_deg(double a, double b) { return std::abs(wrap_deg(a - b)); }

namespace {
// Camera axes at yaw = pitch = roll = 0: forward (z) = +x world, right (x) = -y, down (y) = -z.
Mat3 level_world_from_cam() {
  Mat3 r;
  r << 0, 0, 1,  //
      -1, 0, 0,  //
      0, -1, 0;
  return r;
}
}  // namespace

Mat3 world_from_cam_rotation(double yaw_deg, double pitch_deg, double roll_deg) {
  const Eigen::AngleAxisd yaw(deg_to_rad(yaw_deg), Vec3::UnitZ());
  const Eigen::AngleAxisd pitch(-deg_to_rad(pitch_deg), Vec3::UnitY());
  const Eigen::AngleAxisd roll(deg_to_rad(roll_deg), Vec3::UnitZ());
  return yaw.toRotationMatrix() * pitch.toRotationMatrix() * level_world_from_cam() *
         roll.toRotationMatrix();
}

YawPitchRoll yaw_pitch_roll_from_world_from_cam(const Mat3& r) {
  const Vec3 forward = r.col(2);
  YawPitchRoll out;
  out.yaw_deg = wrap_deg(rad_to_deg(std::atan2(forward.y(), forward.x())));
  out.pitch_deg = rad_to_deg(std::asin(std::clamp(forward.z(), -1.0, 1.0)));
  const Mat3 no_roll = world_from_cam_rotation(out.yaw_deg, out.pitch_deg, 0.0);
  const Mat3 roll = no_roll.transpose() * r;
  out.roll_deg = rad_to_deg(std::atan2(roll(1, 0), roll(0, 0)));
  return out;
}

Vec2 point_in_ego(const Pose2& ego, const Vec2& p) {
  const double c = std::cos(deg_to_rad(ego.yaw_deg)), s = std::sin(deg_to_rad(ego.yaw_deg));
  const Vec2 d = p - ego.position;
  return Vec2(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
}

double yaw_in_ego_deg(const Pose2& ego, double yaw_deg) { return wrap_deg(yaw_deg - ego.yaw_deg); }

Pose2 pose_in_ego(const Pose2& ego, const Pose2& pose) {
  return Pose2{point_in_ego(ego, pose.position), yaw_in_ego_deg(ego, pose.yaw_deg)};
}

double round_to(double value, double quantum) {
  const double r = std::round(value / quantum) * quantum;
  return r == 0.0 ? 0.0 : r;  // no "-0"
}

}  // namespace csrd
