// Pinhole camera with OpenCV axes; pixel (0,0) covers [0,1)x[0,1), centres at +0.5.
#pragma once

#include "core/geometry.h"

namespace csrd {

struct PinholeCamera {
  int width = 0;
  int height = 0;
  Mat3 K = Mat3::Identity();
  Rigid3 cam_from_world = Rigid3::Identity();

  Vec3 position_in_world() const { return cam_from_world.inverse().translation(); }
  // (u, v, depth along the optical axis); depth <= 0 means behind the camera.
  Vec3 project(const Vec3& point_in_world) const;
  bool in_image(double u, double v) const { return u >= 0 && v >= 0 && u < width && v < height; }
  // Unit direction in world of the ray through image point (u, v).
  Vec3 ray_direction_in_world(double u, double v) const;
};

// Intrinsics of the authors' LocoNet for a W x H image: fx = W*5.7/7.2, fy = H*5.7/5.4.
Mat3 intrinsics_from_sensor(int width, int height, double focal_mm, double sensor_width_mm,
                            double sensor_height_mm);

}  // namespace csrd
