#include "pipeline/facing_network.h"

#include <cmath>

#include "core/error.h"

namespace csrd {

FacingNetwork FacingNetwork::load(const std::filesystem::path& onnx_path) {
  const CropNetworkKind kind{"facing network", "csrd-facing-card 1",
                             "train it with scripts/train_facing.py, docs/reid.md"};
  FacingNetwork f;
  f.net_ = CropNetwork::load(onnx_path, kind, [](const JsonView&) { return 2; });
  return f;
}

std::vector<Vec2> FacingNetwork::facing_of_crops(const std::vector<BgrImage>& crops) const {
  std::vector<Vec2> out;
  const MatX m = net_.forward(crops);
  for (int i = 0; i < m.rows(); ++i) out.emplace_back(m(i, 0), m(i, 1));
  return out;
}

const Json& FacingNetwork::card() const { return net_.card(); }
const std::filesystem::path& FacingNetwork::path() const { return net_.path(); }

std::filesystem::path default_facing_network_path(const std::string& preset) {
  return default_loconet_path(preset).parent_path() / ("facing_" + preset + ".onnx");
}

double fused_yaw_deg(const BevPoint& point, const Vec2& crop_facing, double weight) {
  // facing = heading - bearing(person -> camera), so heading = facing + that bearing.
  const double to_camera = std::atan2(-point.y, -point.x);
  const double c = std::cos(to_camera), s = std::sin(to_camera);
  const Vec2 crop_heading(c * crop_facing.x() - s * crop_facing.y(),
                          s * crop_facing.x() + c * crop_facing.y());
  const double yaw = deg_to_rad(point.yaw_deg);
  const Vec2 sum = Vec2(std::cos(yaw), std::sin(yaw)) + weight * crop_heading;
  if (sum.squaredNorm() < 1e-12) return point.yaw_deg;
  return wrap_deg(rad_to_deg(std::atan2(sum.y(), sum.x())));
}

}  // namespace csrd
