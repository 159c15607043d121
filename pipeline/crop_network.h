// An ONNX network over person crops (128x64 BGR, pipeline/reid_crops.h) run by OpenCV DNN,
// with a JSON card beside it (<name>.json) that records how it was trained and the ONNX
// file's SHA-256. When the card's input has a mean and std, the graph takes (x - mean) / std
// of the 0-255 crop and csrd computes it while filling the input blob (as a graph layer it
// costs OpenCV DNN more than the blob does); otherwise the graph takes the crop as it is. What the
// re-id network (reid_network.h) and the facing network (facing_network.h) share: loading, checking
// and running the file. No Python at run time.
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/json_io.h"
#include "pipeline/appearance.h"
#include "pipeline/mlp.h"

namespace csrd {

// What a kind of crop network is called in errors and which card it carries.
struct CropNetworkKind {
  std::string what;         // "re-id network"
  std::string card_format;  // "csrd-reid-card 1"
  std::string how_to_make;  // "train it with scripts/train_reid.py, docs/reid.md"
};

class CropNetwork {
 public:
  // Reads the ONNX file and its card and runs the network once. InputError naming the file
  // when either is missing or malformed, when the card's format or input size is not the
  // expected or its input mean / std malformed, when the ONNX bytes do not match the card's
  // SHA-256, or when OpenCV DNN cannot run them or gives other than `outputs_per_crop`
  // numbers for one crop.
  static CropNetwork load(const std::filesystem::path& onnx_path, const CropNetworkKind& kind,
                          const std::function<int(const JsonView& card)>& outputs_per_crop);

  // One row of outputs per crop (crops x outputs, OpenCV DNN's floats). Thread-safe: each
  // thread runs its own copy of the network; rows do not depend on the thread, the batch or
  // its order.
  MatX forward(const std::vector<BgrImage>& crops) const;
  int outputs() const;
  const Json& card() const;
  const std::filesystem::path& path() const;

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
};

}  // namespace csrd
