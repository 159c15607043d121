// The bootstrap over frames on cases with a known answer: the spread of a mean of n
// independent per-frame errors is sd / sqrt(n), that of a share p is sqrt(p (1 - p) / n);
// and the draws are a pure function of the seed.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "core/rng.h"
#include "eval/bootstrap.h"
#include "eval/evaluation.h"

namespace csrd {
namespace {

// One camera per frame with the given position error (and a fixed 1 deg orientation
// error), everything else empty.
EvalResult frames_with_camera_errors(const std::vector<double>& pos_errors) {
  EvalResult r;
  for (size_t i = 0; i < pos_errors.size(); ++i) {
    FrameResult f;
    f.frame = static_cast<int>(i);
    f.predicted = true;
    CameraError c;
    c.frame = f.frame;
    c.view = 2;
    c.error.scored = true;
    c.error.pos = pos_errors[i];
    c.error.ori_deg = 1.0;
    f.cameras.push_back(c);
    r.frames.push_back(f);
  }
  summarize_frames(r.frames, r);
  return r;
}

// The plug-in (1 / n) standard deviation the bootstrap of a mean converges to.
double plugin_sd(const std::vector<double>& x) {
  const double mean = std::accumulate(x.begin(), x.end(), 0.0) / x.size();
  double ss = 0;
  for (double v : x) ss += (v - mean) * (v - mean);
  return std::sqrt(ss / x.size());
}

TEST(Bootstrap, SpreadOfAMeanIsSdOverRootN) {
  Rng rng(7);
  std::vector<double> errors;
  for (int i = 0; i < 40; ++i) errors.push_back(std::abs(rng.normal(3.0, 1.5)));
  BootstrapOptions o;
  o.resamples = 2000;  // Monte Carlo error of the SD ~ 1 / sqrt(2 B) ~ 1.6 %
  const auto sd = bootstrap_sd(frames_with_camera_errors(errors), o);
  const double expected = plugin_sd(errors) / std::sqrt(40.0);
  EXPECT_NEAR(sd.at("Cam.Pos.Avg"), expected, 0.08 * expected);
  // Every frame has the same orientation error: no spread at all.
  EXPECT_DOUBLE_EQ(sd.at("Cam.Ori.Avg"), 0.0);
  // Nothing to score (no subjects): no spread to measure.
  EXPECT_TRUE(std::isnan(sd.at("Sub.Pos.Avg")));
}

TEST(Bootstrap, SpreadOfAShareIsBinomial) {
  // 10 of 40 cameras within 1 m: Cam.Pos@1 = 25 %, spread 100 sqrt(p (1 - p) / n).
  std::vector<double> errors(40, 3.0);
  for (int i = 0; i < 10; ++i) errors[i * 4] = 0.2;
  BootstrapOptions o;
  o.resamples = 2000;
  const auto sd = bootstrap_sd(frames_with_camera_errors(errors), o);
  const double expected = 100.0 * std::sqrt(0.25 * 0.75 / 40.0);
  EXPECT_NEAR(sd.at("Cam.Pos@1"), expected, 0.08 * expected);
}

TEST(Bootstrap, DrawsArePureFunctionsOfTheSeed) {
  const std::vector<int> a = bootstrap_draw(24, 3, 2024);
  EXPECT_EQ(a, bootstrap_draw(24, 3, 2024));
  EXPECT_NE(a, bootstrap_draw(24, 4, 2024));
  EXPECT_NE(a, bootstrap_draw(24, 3, 2025));
  ASSERT_EQ(a.size(), 24u);
  for (int i : a) {
    EXPECT_GE(i, 0);
    EXPECT_LT(i, 24);
  }
  EXPECT_TRUE(bootstrap_draw(0, 0, 1).empty());

  Rng rng(3);
  std::vector<double> errors;
  for (int i = 0; i < 20; ++i) errors.push_back(rng.uniform(0, 5));
  const EvalResult r = frames_with_camera_errors(errors);
  BootstrapOptions o;
  EXPECT_EQ(bootstrap_sd(r, o).at("Cam.Pos.Avg"), bootstrap_sd(r, o).at("Cam.Pos.Avg"));
  BootstrapOptions other = o;
  other.seed = o.seed + 1;
  EXPECT_NE(bootstrap_sd(r, o).at("Cam.Pos.Avg"), bootstrap_sd(r, other).at("Cam.Pos.Avg"));
}

TEST(Bootstrap, NoFramesNoSpread) {
  EvalResult empty;
  summarize_frames({}, empty);
  const auto sd = bootstrap_sd(empty, BootstrapOptions{});
  ASSERT_FALSE(sd.empty());  // every metric is listed ...
  for (const auto& [name, v] : sd) EXPECT_TRUE(std::isnan(v)) << name;  // ... without spread
}

}  // namespace
}  // namespace csrd
