// The learned person re-id network (paper §3.5's supervised re-id, trained on csrd's train
// identities by scripts/train_reid.py): a crop network (crop_network.h) whose card also
// records its scores on held-out people and the calibration of its cosine similarity.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/detections.h"
#include "core/json_io.h"
#include "pipeline/appearance.h"
#include "pipeline/mlp.h"

namespace csrd {

// p(same person | cosine) = sigmoid(bias + scale * cosine), fitted on held-out identities.
struct ReidCalibration {
  double bias = 0, scale = 1;
  double similarity(double cosine) const;
};

class ReidNetwork {
 public:
  // Reads the ONNX file and its card. InputError naming the file when either is missing or
  // malformed, when the ONNX bytes do not match the card's SHA-256, or when OpenCV DNN
  // cannot run them.
  static ReidNetwork load(const std::filesystem::path& onnx_path);

  int dims() const;
  const Json& card() const;
  const std::filesystem::path& path() const;

  // L2-normalised embeddings of 128x64 crops (pipeline/reid_crops.h), one per crop, batched.
  // Thread-safe: each thread runs its own copy of the network. Results do not depend on
  // the thread, the batch or its order.
  std::vector<VecX> embed_crops(const std::vector<BgrImage>& crops) const;
  // The crops of an image's detections, embedded.
  std::vector<VecX> embed(const BgrImage& image, const std::vector<Detection>& detections) const;

  // Probability-like similarity in (0, 1): sigmoid(bias + scale * cosine), calibrated on
  // held-out identities (0.5 = as likely the same person as not, with equal priors).
  // `weights` (dims, >= 0) weigh the cosine's terms (the self-supervised variant); empty =
  // the plain cosine.
  double similarity(const VecX& a, const VecX& b, const VecX& weights = VecX()) const;
  const ReidCalibration& calibration() const;

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
};

// Weighted cosine of two embeddings (weights empty = plain cosine); 0 for a zero vector.
double weighted_cosine(const VecX& a, const VecX& b, const VecX& weights);

// assets/models/reid_<preset>.onnx, beside the preset's LocoNet weights.
std::filesystem::path default_reid_network_path(const std::string& preset);

}  // namespace csrd
