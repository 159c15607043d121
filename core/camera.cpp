#include "core/camera.h"

namespace csrd {

Vec3 PinholeCamera::project(const Vec3& point_in_world) const {
  const Vec3 p = cam_from_world * point_in_world;
  const Vec3 uvw = K * p;
  return Vec3(uvw.x() / uvw.z(), uvw.y() / uvw.z(), p.z());
}

Vec3 PinholeCamera::ray_direction_in_world(double u, double v) const {
  const Vec3 dir_in_cam((u - K(0, 2)) / K(0, 0), (v - K(1, 2)) / K(1, 1), 1.0);
  return (cam_from_world.linear().transpose() * dir_in_cam).normalized();
}

Mat3 intrinsics_from_sensor(int width, int height, double focal_mm, double sensor_width_mm,
                            double sensor_height_mm) {
  Mat3 K = Mat3::Identity();
  K(0, 0) = width * focal_mm / sensor_width_mm;
  K(1, 1) = height * focal_mm / sensor_height_mm;
  K(0, 2) = width / 2.0;
  K(1, 2) = height / 2.0;
  return K;
}

}  // namespace csrd
