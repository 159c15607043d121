// The facing network (scripts/train_facing.py): which way a person faces, from the person's
// crop, which shows what 2D keypoints cannot (the face, the hair, the front of the clothes).
// A crop network (crop_network.h) with a two-number output per crop.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/detections.h"
#include "core/geometry.h"
#include "core/json_io.h"
#include "pipeline/appearance.h"
#include "pipeline/crop_network.h"
#include "pipeline/loconet.h"

namespace csrd {

class FacingNetwork {
 public:
  // The ONNX file and its card ("csrd-facing-card 1"); InputError naming the file as for
  // CropNetwork::load.
  static FacingNetwork load(const std::filesystem::path& onnx_path);

  // Per 128x64 crop (pipeline/reid_crops.h): the expected (cos, sin) of the person's facing
  // relative to the direction from the person to the camera (0 = towards the camera,
  // positive = the right side towards it: core facing_deg). Its length, 0 to 1, is how sure
  // the crop is; short when front and back look alike.
  std::vector<Vec2> facing_of_crops(const std::vector<BgrImage>& crops) const;
  const Json& card() const;
  const std::filesystem::path& path() const;

 private:
  CropNetwork net_;
};

// assets/models/facing_<preset>.onnx, beside the preset's LocoNet weights.
std::filesystem::path default_facing_network_path(const std::string& preset);

// The face yaw of `point` (in its camera's ego frame, the camera at the origin) from the
// circular mean of LocoNet's unit vector and `weight` times the crop's facing vector turned
// into the ego frame by the bearing from the point to the camera. LocoNet's yaw when the
// sum vanishes.
double fused_yaw_deg(const BevPoint& point, const Vec2& crop_facing, double weight);

}  // namespace csrd
