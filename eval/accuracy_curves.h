// Accuracy-vs-threshold curves of an evaluation: the share of cameras and subjects whose
// error is within a position threshold d (0-3 m) or an orientation threshold r (0-45 deg),
// for cameras (misses count), subjects under the id protocol, and subjects under the match
// protocol (of the visible truth). The PNG and CSV figures (eval/plots.h) and the bench
// report's interactive charts draw the same numbers.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "eval/evaluation.h"

namespace csrd {

struct AccuracyCurves {
  static constexpr std::array<const char*, 3> kSeries = {
      "cameras (misses count)", "subjects, id protocol", "subjects, match (of visible truth)"};
  std::vector<double> position_m;       // thresholds d, 0.01 m apart
  std::vector<double> orientation_deg;  // thresholds r, 0.1 deg apart
  // [series][threshold], percent; NaN where the series has nothing to score.
  std::array<std::vector<double>, 3> position_percent, orientation_percent;
};

AccuracyCurves accuracy_curves(const EvalResult& result);

}  // namespace csrd
