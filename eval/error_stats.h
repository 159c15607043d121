// Position / orientation error statistics shared by the camera and subject metrics:
// averages over scored items and the share of items within fixed thresholds.
#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <vector>

namespace csrd {

// The paper's thresholds: meters for positions, degrees for orientations.
inline constexpr std::array<double, 3> kPosThresholds = {0.5, 1.0, 1.5};
inline constexpr std::array<double, 3> kOriThresholdsDeg = {5.0, 10.0, 15.0};

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct PoseError {
  bool scored = false;  // false: expected but not predicted (a miss)
  double pos = 0.0;     // meters
  double ori_deg = 0.0;
};

struct ErrorStats {
  int expected = 0;  // denominator of the threshold shares (misses included)
  int scored = 0;    // items with a prediction; the averages run over these
  double pos_avg = kNaN, ori_avg_deg = kNaN;
  std::array<double, 3> pos_at_percent{}, ori_at_percent{};  // share with error < threshold
  double coverage_percent() const { return expected ? 100.0 * scored / expected : kNaN; }
};

ErrorStats summarize_errors(const std::vector<PoseError>& errors);

// Share (percent) of `errors` with pos < threshold (or ori_deg < threshold when
// `orientation`); misses count in the denominator and never as within.
double share_within_percent(const std::vector<PoseError>& errors, double threshold,
                            bool orientation);

}  // namespace csrd
