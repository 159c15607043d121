#include "pipeline/reid_network.h"

#include <cmath>

#include <tbb/enumerable_thread_specific.h>
#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>

#include "core/error.h"
#include "core/sha256.h"
#include "pipeline/loconet.h"
#include "pipeline/reid_crops.h"

namespace csrd {

struct ReidNetwork::Impl {
  std::filesystem::path path;
  std::string onnx_bytes;
  Json card;
  int dims = 0;
  ReidCalibration calibration;
  // cv::dnn::Net::forward is not re-entrant: one network per thread, made on first use.
  mutable tbb::enumerable_thread_specific<std::unique_ptr<cv::dnn::Net>> nets;

  cv::dnn::Net& net() const {
    auto& slot = nets.local();
    if (!slot) {
      slot = std::make_unique<cv::dnn::Net>(
          cv::dnn::readNetFromONNX(onnx_bytes.data(), onnx_bytes.size()));
      slot->setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
      slot->setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
    }
    return *slot;
  }

  cv::Mat forward(const std::vector<BgrImage>& crops) const {
    std::vector<cv::Mat> mats;
    for (const BgrImage& c : crops) {
      CSRD_CHECK(c.width == kReidCropWidth && c.height == kReidCropHeight, "crop size");
      mats.emplace_back(c.height, c.width, CV_8UC3, const_cast<unsigned char*>(c.bgr.data()));
    }
    const cv::Mat blob = cv::dnn::blobFromImages(
        mats, 1.0, cv::Size(kReidCropWidth, kReidCropHeight), cv::Scalar(), false, false, CV_32F);
    cv::dnn::Net& n = net();
    n.setInput(blob);
    return n.forward().clone();
  }
};

ReidNetwork ReidNetwork::load(const std::filesystem::path& onnx_path) {
  auto impl = std::make_shared<Impl>();
  impl->path = onnx_path;
  const std::filesystem::path card_path =
      std::filesystem::path(onnx_path).replace_extension(".json");
  if (!std::filesystem::exists(onnx_path))
    throw InputError(onnx_path.string(), "",
                     "re-id network not found (train it with scripts/train_reid.py, "
                     "docs/reid.md)");
  if (!std::filesystem::exists(card_path))
    throw InputError(card_path.string(), "", "the re-id network's card is missing");
  impl->card = read_json_file(card_path);
  const JsonView v(impl->card, card_path.string());
  if (v.at("format").as_string() != "csrd-reid-card 1")
    v.at("format").fail("expected \"csrd-reid-card 1\"");
  const JsonView input = v.at("input");
  if (input.at("width").as_int() != kReidCropWidth ||
      input.at("height").as_int() != kReidCropHeight)
    input.fail("expected a " + std::to_string(kReidCropWidth) + "x" +
               std::to_string(kReidCropHeight) + " input");
  impl->dims = v.at("embedding_dims").as_int();
  if (impl->dims <= 0 || impl->dims > 4096) v.at("embedding_dims").fail("expected 1 to 4096");
  impl->calibration.bias = v.at("calibration").at("bias").as_number();
  impl->calibration.scale = v.at("calibration").at("scale").as_number();
  impl->onnx_bytes = read_file_bytes(onnx_path, size_t{256} << 20);
  if (sha256_hex(impl->onnx_bytes) != v.at("onnx_sha256").as_string())
    throw InputError(onnx_path.string(), "",
                     "SHA-256 differs from the card's onnx_sha256 (" + card_path.string() +
                         "): corrupt or replaced without its card");
  // Parse and run once here, so a bad file fails at load, not inside a frame.
  try {
    const BgrImage grey{kReidCropWidth, kReidCropHeight,
                        std::vector<unsigned char>(kReidCropWidth * kReidCropHeight * 3, 128)};
    const cv::Mat out = impl->forward({grey});
    if (out.dims != 2 || out.rows != 1 || out.cols != impl->dims)
      throw InputError(onnx_path.string(), "",
                       "output is not 1 x " + std::to_string(impl->dims) + " for one crop");
  } catch (const cv::Exception& e) {
    throw InputError(onnx_path.string(), "", std::string("OpenCV DNN cannot run it: ") + e.what());
  }
  ReidNetwork r;
  r.impl_ = std::move(impl);
  return r;
}

int ReidNetwork::dims() const { return impl_->dims; }
const Json& ReidNetwork::card() const { return impl_->card; }
const std::filesystem::path& ReidNetwork::path() const { return impl_->path; }
const ReidCalibration& ReidNetwork::calibration() const { return impl_->calibration; }

double ReidCalibration::similarity(double cosine) const {
  return 1.0 / (1.0 + std::exp(-(bias + scale * cosine)));
}

std::vector<VecX> ReidNetwork::embed_crops(const std::vector<BgrImage>& crops) const {
  std::vector<VecX> out;
  if (crops.empty()) return out;
  const cv::Mat m = impl_->forward(crops);
  CSRD_CHECK(m.rows == static_cast<int>(crops.size()) && m.cols == impl_->dims, "output shape");
  for (int i = 0; i < m.rows; ++i) {
    VecX e(impl_->dims);
    for (int k = 0; k < impl_->dims; ++k) e(k) = m.at<float>(i, k);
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
