// Person crops for the re-id network: one geometry shared by training (csrd crops writes
// labelled crops of a dataset's train split) and inference (pipeline/reid_network.h crops
// the same way), so the network sees people exactly as it was trained on them.
#pragma once

#include <filesystem>
#include <string>

#include "core/detections.h"
#include "core/split.h"
#include "pipeline/appearance.h"

namespace csrd {

constexpr int kReidCropWidth = 64;
constexpr int kReidCropHeight = 128;

// The detection's box widened (or heightened) about its centre to the crop's 1:2 aspect,
// resampled to kReidCropWidth x kReidCropHeight (area averaging when shrinking, bilinear
// when enlarging); pixels outside the image are mid-grey. Deterministic.
BgrImage reid_crop(const BgrImage& image, const Detection& detection);

struct ReidCropRequest {
  std::filesystem::path dataset, detections;  // the id sidecar lies beside the detections
  std::filesystem::path out;                  // a new or empty folder
  Split split = "train";
  double min_height_px = 24;  // smaller detections carry too little appearance to learn from
};

struct ReidCropSummary {
  int frames = 0, images = 0, crops = 0, identities = 0;
  int skipped_false = 0, skipped_small = 0;
};

// Writes <out>/crops/<identity>_c<view>_f<frame>_d<index>.png (Market-1501-like names) and,
// last, <out>/crops.json listing every crop with its identity (the annotations' appearance
// identity, from the id sidecar's subject), frame, view, detection index and facing_deg
// (the person's heading relative to the camera, core/person_view_context.h: the label a
// facing estimator trains on). Labels come from ground truth: this is training data, never
// a method's input.
ReidCropSummary write_reid_crops(const ReidCropRequest& request);

}  // namespace csrd
