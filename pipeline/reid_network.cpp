#include "pipeline/reid_network.h"

#include <cmath>

#include "pipeline/crop_network.h"
#include "pipeline/loconet.h"
#include "pipeline/reid_crops.h"

namespace csrd {

struct ReidNetwork::Impl {
  CropNetwork net;
  int dims = 0;
  ReidCalibration calibration;
};

ReidNetwork ReidNetwork::load(const std::filesystem::path& onnx_path) {
  auto impl = std::make_shared<Impl>();
  const CropNetworkKind kind{"re-id network", "csrd-reid-card 1",
                             "train it with scripts/train_reid.py, docs/reid.md"};
  impl->net = CropNetwork::load(onnx_path, kind, [&](const JsonView& card) {
    impl->dims = card.at("embedding_dims").as_int();
    if (impl->dims <= 0 || impl->dims > 4096) card.at("embedding_dims").fail("expected 1 to 4096");
    impl->calibration.bias = card.at("calibration").at("bias").as_number();
    impl->calibration.scale = card.at("calibration").at("scale").as_number();
    return impl->dims;
  });
  ReidNetwork r;
  r.impl_ = std::move(impl);
  return r;
}

int ReidNetwork::dims() const { return impl_->dims; }
const Json& ReidNetwork::card() const { return impl_->net.card(); }
const std::filesystem::path& ReidNetwork::path() const { return impl_->net.path(); }
const ReidCalibration& ReidNetwork::calibration() const { return impl_->calibration; }

double ReidCalibration::similarity(double cosine) const {
  return 1.0 / (1.0 + std::exp(-(bias + scale * cosine)));
}

std::vector<VecX> ReidNetwork::embed_crops(const std::vector<BgrImage>& crops) const {
  std::vector<VecX> out;
  const MatX m = impl_->net.forward(crops);
  for (int i = 0; i < m.rows(); ++i) {
    VecX e = m.row(i).transpose();
    const double n = e.norm();
    if (n > 0) e /= n;
    out.push_back(std::move(e));
  }
  return out;
}

std::vector<VecX> ReidNetwork::embed(const BgrImage& image,
                                     const std::vector<Detection>& detections) const {
  std::vector<BgrImage> crops;
  for (const Detection& d : detections) crops.push_back(reid_crop(image, d));
  return embed_crops(crops);
}

double weighted_cosine(const VecX& a, const VecX& b, const VecX& w) {
  double ab, aa, bb;
  if (w.size() == 0) {
    ab = a.dot(b), aa = a.squaredNorm(), bb = b.squaredNorm();
  } else {
    ab = (w.array() * a.array() * b.array()).sum();
    aa = (w.array() * a.array().square()).sum();
    bb = (w.array() * b.array().square()).sum();
  }
  return aa > 0 && bb > 0 ? ab / std::sqrt(aa * bb) : 0.0;
}

double ReidNetwork::similarity(const VecX& a, const VecX& b, const VecX& weights) const {
  return impl_->calibration.similarity(weighted_cosine(a, b, weights));
}

std::filesystem::path default_reid_network_path(const std::string& preset) {
  return default_loconet_path(preset).parent_path() / ("reid_" + preset + ".onnx");
}

}  // namespace csrd
