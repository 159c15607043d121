// Weight-free appearance features (pipeline/README.md): HSV colour histograms over
// body parts located by the keypoints (head, torso, thighs, shins), falling back to
// horizontal stripes of the box where joints are missing. Chromatic pixels vote in a
// hue x saturation histogram, achromatic ones (low saturation or very dark) in a value
// histogram, so grey, black and white clothes are told apart. Each part's histogram is
// L1-normalised and square-rooted (Hellinger), so the concatenation has unit L2 norm per
// part; the similarity of two features is their cosine, which lies in [0, 1].
#pragma once

#include <filesystem>
#include <vector>

#include "core/detections.h"
#include "pipeline/mlp.h"

namespace csrd {

constexpr int kAppearanceHueBins = 12;
constexpr int kAppearanceSatBins = 3;
constexpr int kAppearanceValBins = 6;
constexpr int kAppearanceParts = 4;  // head, torso, thighs, shins
constexpr int kAppearanceBinsPerPart = kAppearanceHueBins * kAppearanceSatBins + kAppearanceValBins;
constexpr int kAppearanceDims = kAppearanceParts * kAppearanceBinsPerPart;

// 8-bit BGR pixels, row-major (what cv::imread gives), kept free of OpenCV types so the
// header does not need OpenCV.
struct BgrImage {
  int width = 0, height = 0;
  std::vector<unsigned char> bgr;  // width * height * 3
  bool empty() const { return width == 0 || height == 0; }
};

// cv::imread; an InputError when the file cannot be read.
BgrImage read_bgr_image(const std::filesystem::path& path);

// cv::imwrite (tests and debugging).
void write_bgr_image(const std::filesystem::path& path, const BgrImage& image);

// One feature per detection (kAppearanceDims); a part with no pixels is all zeros.
std::vector<VecX> appearance_features(const BgrImage& image,
                                      const std::vector<Detection>& detections);

// Cosine of two features (the mean over the parts both have); 0 when none is shared.
double appearance_similarity(const VecX& a, const VecX& b);
// Per-bin weighted variant used by the self-supervised metric (weights >= 0).
double weighted_appearance_similarity(const VecX& a, const VecX& b, const VecX& weights);

}  // namespace csrd
