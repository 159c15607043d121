#include "pipeline/appearance.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace csrd {

BgrImage read_bgr_image(const std::filesystem::path& path) {
  const cv::Mat m = cv::imread(path.string(), cv::IMREAD_COLOR);
  if (m.empty()) throw InputError(path.string(), "", "cannot read image");
  BgrImage img;
  img.width = m.cols;
  img.height = m.rows;
  // One copy, no zero-fill first: decoding is most of a frame's time outside the networks.
  img.bgr.reserve(static_cast<size_t>(m.cols) * m.rows * 3);
  for (int r = 0; r < m.rows; ++r)
    img.bgr.insert(img.bgr.end(), m.ptr<unsigned char>(r), m.ptr<unsigned char>(r) + 3 * m.cols);
  return img;
}

void write_bgr_image(const std::filesystem::path& path, const BgrImage& image) {
  cv::Mat m(image.height, image.width, CV_8UC3, const_cast<unsigned char*>(image.bgr.data()));
  if (!cv::imwrite(path.string(), m)) throw InputError(path.string(), "", "cannot write image");
}

namespace {

struct Rect {
  double x1, y1, x2, y2;
};

// Part regions: from the keypoints where the joints exist, else fixed fractions of the
// box height (head 0-0.14, torso 0.16-0.5, thighs 0.5-0.75, shins 0.75-1). Regions are
// narrowed to the middle of the body so background and neighbours contribute less.
std::array<Rect, kAppearanceParts> part_regions(const Detection& d) {
  const double bx1 = d.bbox[0], by1 = d.bbox[1], bx2 = d.bbox[2], by2 = d.bbox[3];
  const double bw = bx2 - bx1, bh = by2 - by1, cx = 0.5 * (bx1 + bx2);
  auto stripe = [&](double f1, double f2, double width_frac) {
    return Rect{cx - 0.5 * width_frac * bw, by1 + f1 * bh, cx + 0.5 * width_frac * bw,
                by1 + f2 * bh};
  };
  std::array<Rect, kAppearanceParts> r = {stripe(0.0, 0.14, 0.5), stripe(0.16, 0.5, 0.6),
                                          stripe(0.5, 0.75, 0.6), stripe(0.75, 1.0, 0.6)};
  auto has = [&](int j) { return d.keypoints[j].conf > 0; };
  auto kp = [&](int j) { return d.keypoints[j]; };
  // Torso: between the shoulders and the hips.
  if (has(kLeftShoulder) && has(kRightShoulder) && has(kLeftHip) && has(kRightHip)) {
    const double xs[4] = {kp(kLeftShoulder).u, kp(kRightShoulder).u, kp(kLeftHip).u,
                          kp(kRightHip).u};
    const double ys[4] = {kp(kLeftShoulder).v, kp(kRightShoulder).v, kp(kLeftHip).v,
                          kp(kRightHip).v};
    const double x1 = *std::min_element(xs, xs + 4), x2 = *std::max_element(xs, xs + 4);
    const double y1 = std::min(ys[0], ys[1]), y2 = std::max(ys[2], ys[3]);
    const double mx = 0.5 * (x1 + x2), hw = std::max(0.5 * (x2 - x1), 0.12 * bw) * 0.8;
    r[1] = {mx - hw, y1 + 0.1 * (y2 - y1), mx + hw, y2};
  }
  // Thighs: hips to knees; shins: knees to ankles (both legs together).
  auto leg_box = [&](int a1, int a2, int b1, int b2, Rect& out) {
    if (!(has(a1) && has(a2) && has(b1) && has(b2))) return;
    const double xs[4] = {kp(a1).u, kp(a2).u, kp(b1).u, kp(b2).u};
    const double y1 = std::min(kp(a1).v, kp(a2).v), y2 = std::max(kp(b1).v, kp(b2).v);
    const double x1 = *std::min_element(xs, xs + 4), x2 = *std::max_element(xs, xs + 4);
    const double mx = 0.5 * (x1 + x2), hw = std::max(0.5 * (x2 - x1), 0.1 * bw);
    out = {mx - hw, y1, mx + hw, y2};
  };
  leg_box(kLeftHip, kRightHip, kLeftKnee, kRightKnee, r[2]);
  leg_box(kLeftKnee, kRightKnee, kLeftAnkle, kRightAnkle, r[3]);
  // Head: around the face joints, the size of the head from the shoulder span or box.
  double hx = 0, hy = 0;
  int hn = 0;
  for (int j = kNose; j <= kRightEar; ++j)
    if (has(j)) hx += kp(j).u, hy += kp(j).v, ++hn;
  if (hn > 0) {
    hx /= hn, hy /= hn;
    const double s = 0.07 * bh;
    r[0] = {hx - s, hy - 1.2 * s, hx + s, hy + 0.8 * s};
  }
  return r;
}

void bgr_to_hsv(unsigned char b8, unsigned char g8, unsigned char r8, double& h, double& s,
                double& v) {
  const double b = b8 / 255.0, g = g8 / 255.0, r = r8 / 255.0;
  const double mx = std::max({r, g, b}), mn = std::min({r, g, b}), c = mx - mn;
  v = mx;
  s = mx > 0 ? c / mx : 0;
  if (c <= 0) {
    h = 0;
  } else if (mx == r) {
    h = std::fmod((g - b) / c + 6.0, 6.0);
  } else if (mx == g) {
    h = (b - r) / c + 2.0;
  } else {
    h = (r - g) / c + 4.0;
  }
  h /= 6.0;  // [0, 1)
}

}  // namespace

std::vector<VecX> appearance_features(const BgrImage& image,
                                      const std::vector<Detection>& detections) {
  std::vector<VecX> out;
  for (const Detection& d : detections) {
    VecX f = VecX::Zero(kAppearanceDims);
    const auto regions = part_regions(d);
    for (int p = 0; p < kAppearanceParts; ++p) {
      const Rect& rc = regions[p];
      // Clamped in floating point first: a box far outside the image must not overflow
      // the conversion to int.
      auto clamp_px = [](double x, int hi) {
        return static_cast<int>(std::clamp(x, 0.0, static_cast<double>(hi)));
      };
      const int x1 = clamp_px(std::floor(rc.x1), image.width);
      const int y1 = clamp_px(std::floor(rc.y1), image.height);
      const int x2 = clamp_px(std::ceil(rc.x2), image.width);
      const int y2 = clamp_px(std::ceil(rc.y2), image.height);
      auto seg = f.segment(p * kAppearanceBinsPerPart, kAppearanceBinsPerPart);
      double total = 0;
      for (int y = y1; y < y2; ++y)
        for (int x = x1; x < x2; ++x) {
          const unsigned char* px = &image.bgr[(static_cast<size_t>(y) * image.width + x) * 3];
          double h, s, v;
          bgr_to_hsv(px[0], px[1], px[2], h, s, v);
          if (s < 0.2 || v < 0.15) {
            const int bin =
                kAppearanceHueBins * kAppearanceSatBins +
                std::min(kAppearanceValBins - 1, static_cast<int>(v * kAppearanceValBins));
            seg(bin) += 1;
          } else {
            // Hue votes softly into the two nearest (circular) bins, so a colour on a
            // bin edge does not flip between bins with JPEG noise.
            const double hf = h * kAppearanceHueBins - 0.5;
            const int h0 = static_cast<int>(std::floor(hf));
            const double frac = hf - h0;
            const int lo = (h0 + kAppearanceHueBins) % kAppearanceHueBins;
            const int hi = (lo + 1) % kAppearanceHueBins;
            const int sb = std::min(kAppearanceSatBins - 1,
                                    static_cast<int>((s - 0.2) / 0.8 * kAppearanceSatBins));
            seg(lo * kAppearanceSatBins + sb) += 1 - frac;
            seg(hi * kAppearanceSatBins + sb) += frac;
          }
          total += 1;
        }
      if (total > 0) seg = (seg / total).cwiseSqrt();
    }
    out.push_back(std::move(f));
  }
  return out;
}

double weighted_appearance_similarity(const VecX& a, const VecX& b, const VecX& weights) {
  double sum = 0;
  int parts = 0;
  for (int p = 0; p < kAppearanceParts; ++p) {
    const auto sa = a.segment(p * kAppearanceBinsPerPart, kAppearanceBinsPerPart);
    const auto sb = b.segment(p * kAppearanceBinsPerPart, kAppearanceBinsPerPart);
    const auto w = weights.segment(p * kAppearanceBinsPerPart, kAppearanceBinsPerPart);
    const double na = (sa.array().square() * w.array()).sum();
    const double nb = (sb.array().square() * w.array()).sum();
    if (na <= 0 || nb <= 0) continue;
    sum += (sa.array() * sb.array() * w.array()).sum() / std::sqrt(na * nb);
    ++parts;
  }
  return parts ? std::clamp(sum / parts, 0.0, 1.0) : 0.0;
}

double appearance_similarity(const VecX& a, const VecX& b) {
  return weighted_appearance_similarity(a, b, VecX::Ones(a.size()));
}

}  // namespace csrd
