#include "pipeline/crop_network.h"

#include <array>

#include <tbb/enumerable_thread_specific.h>
#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>

#include "core/error.h"
#include "core/sha256.h"
#include "pipeline/reid_crops.h"

namespace csrd {

struct CropNetwork::Impl {
  std::filesystem::path path;
  std::string onnx_bytes;
  Json card;
  int outputs = 0;
  // The card's per-channel input normalisation, as the network's first layer would apply it:
  // x * scale + offset with scale = 1 / std and offset = -mean / std (identity without one).
  std::array<float, 3> scale{1.0f, 1.0f, 1.0f};
  std::array<float, 3> offset{0.0f, 0.0f, 0.0f};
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
    constexpr int kPixels = kReidCropWidth * kReidCropHeight;
    const int shape[] = {static_cast<int>(crops.size()), 3, kReidCropHeight, kReidCropWidth};
    cv::Mat blob(4, shape, CV_32F);
    float* out = blob.ptr<float>();
    for (const BgrImage& c : crops) {
      CSRD_CHECK(c.width == kReidCropWidth && c.height == kReidCropHeight, "crop size");
      // NCHW planes, as cv::dnn::blobFromImages writes them, with the normalisation fused in.
      for (int ch = 0; ch < 3; ++ch, out += kPixels) {
        const unsigned char* in = c.bgr.data() + ch;
        for (int i = 0; i < kPixels; ++i)
          out[i] = static_cast<float>(in[3 * i]) * scale[ch] + offset[ch];
      }
    }
    cv::dnn::Net& n = net();
    n.setInput(blob);
    return n.forward().clone();
  }
};

CropNetwork CropNetwork::load(const std::filesystem::path& onnx_path, const CropNetworkKind& kind,
                              const std::function<int(const JsonView& card)>& outputs_per_crop) {
  auto impl = std::make_shared<Impl>();
  impl->path = onnx_path;
  const std::filesystem::path card_path =
      std::filesystem::path(onnx_path).replace_extension(".json");
  if (!std::filesystem::exists(onnx_path))
    throw InputError(onnx_path.string(), "", kind.what + " not found (" + kind.how_to_make + ")");
  if (!std::filesystem::exists(card_path))
    throw InputError(card_path.string(), "", "the " + kind.what + "'s card is missing");
  impl->card = read_json_file(card_path);
  const JsonView v(impl->card, card_path.string());
  if (v.at("format").as_string() != kind.card_format)
    v.at("format").fail("expected \"" + kind.card_format + "\"");
  const JsonView input = v.at("input");
  if (input.at("width").as_int() != kReidCropWidth ||
      input.at("height").as_int() != kReidCropHeight)
    input.fail("expected a " + std::to_string(kReidCropWidth) + "x" +
               std::to_string(kReidCropHeight) + " input");
  if (input.has("mean") || input.has("std")) {
    const JsonView mean = input.at("mean"), std_dev = input.at("std");
    if (mean.size() != 3) mean.fail("expected 3 numbers (B, G, R)");
    if (std_dev.size() != 3) std_dev.fail("expected 3 numbers (B, G, R)");
    for (size_t ch = 0; ch < 3; ++ch) {
      const double m = mean.at(ch).as_number(), sd = std_dev.at(ch).as_number();
      if (!(sd > 0)) std_dev.at(ch).fail("expected a positive number");
      impl->scale[ch] = static_cast<float>(1.0 / sd);
      impl->offset[ch] = static_cast<float>(-m / sd);
    }
  }
  impl->outputs = outputs_per_crop(v);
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
    if (out.dims != 2 || out.rows != 1 || out.cols != impl->outputs)
      throw InputError(onnx_path.string(), "",
                       "output is not 1 x " + std::to_string(impl->outputs) + " for one crop");
  } catch (const cv::Exception& e) {
    throw InputError(onnx_path.string(), "", std::string("OpenCV DNN cannot run it: ") + e.what());
  }
  CropNetwork n;
  n.impl_ = std::move(impl);
  return n;
}

MatX CropNetwork::forward(const std::vector<BgrImage>& crops) const {
  if (crops.empty()) return MatX(0, impl_->outputs);
  const cv::Mat m = impl_->forward(crops);
  CSRD_CHECK(m.rows == static_cast<int>(crops.size()) && m.cols == impl_->outputs, "output shape");
  MatX out(m.rows, m.cols);
  for (int i = 0; i < m.rows; ++i)
    for (int k = 0; k < m.cols; ++k) out(i, k) = m.at<float>(i, k);
  return out;
}
int CropNetwork::outputs() const { return impl_->outputs; }
const Json& CropNetwork::card() const { return impl_->card; }
const std::filesystem::path& CropNetwork::path() const { return impl_->path; }

}  // namespace csrd
