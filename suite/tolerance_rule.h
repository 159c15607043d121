// How a regression baseline turns the measured spread of a metric into its tolerance:
// tolerance = max(floor of the metric's unit, k x bootstrap standard deviation over the
// benchmark's frames). The spread is that of the baseline's own size and method, so a
// method whose frames flip between hypotheses gets room for that, and a stable one
// stays tight; the floor keeps a metric without spread (every frame identical, 0 or
// 100 %) from failing on the smallest change.
#pragma once

#include <cstdint>
#include <string>

#include "core/json_io.h"

namespace csrd {

// More resamples than this change no tolerance measurably and would make --update hang.
constexpr int kMaxBootstrapResamples = 100000;

struct ToleranceRule {
  // 3: hundreds of metrics are checked per baseline, and frames flipping between runs move
  // each by a fraction of its SD; a broken component moves the ones it affects by several.
  double k = 3.0;
  int resamples = 200;  // bootstrap resamples of the frames
  uint64_t seed = 2024;
  // Floors by unit: position averages (m), orientation averages (deg), rates and
  // GeoSim (percentage points).
  double floor_m = 0.05, floor_deg = 0.5, floor_points = 1.0;
};

// The floor of the metric's unit (eval/metric_catalog.h): floor_m, floor_deg or floor_points.
double tolerance_floor(const ToleranceRule& rule, const std::string& metric);

// max(floor, k * sd), k * sd rounded up to 1e-4; the floor alone when sd is not finite.
double tolerance_from_spread(const ToleranceRule& rule, const std::string& metric, double sd);

// {"kind": "bootstrap", "k", "resamples", "seed", "floor": {"m", "deg", "points"}}
Json tolerance_rule_json(const ToleranceRule& rule);
// Throws InputError naming the file and field; absent fields keep their defaults.
ToleranceRule read_tolerance_rule(const JsonView& v);

}  // namespace csrd
