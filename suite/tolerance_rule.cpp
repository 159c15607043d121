#include "suite/tolerance_rule.h"

#include <algorithm>
#include <cmath>

#include "eval/metric_catalog.h"

namespace csrd {

double tolerance_floor(const ToleranceRule& rule, const std::string& metric) {
  switch (require_metric(metric, "regression baseline", metric).unit) {
    case MetricUnit::kMeters:
      return rule.floor_m;
    case MetricUnit::kDegrees:
      return rule.floor_deg;
    case MetricUnit::kPercent:
      return rule.floor_points;
  }
  return rule.floor_points;
}

double tolerance_from_spread(const ToleranceRule& rule, const std::string& metric, double sd) {
  const double floor = tolerance_floor(rule, metric);
  if (!std::isfinite(sd)) return floor;
  // Rounded up to 1e-4 so the file stays readable and the tolerance does not shrink below
  // k * sd (the 1e-6 keeps 3 * 0.4 = 1.2000000000000002 from becoming 1.2001).
  return std::max(floor, std::ceil(rule.k * sd * 1e4 - 1e-6) / 1e4);
}

Json tolerance_rule_json(const ToleranceRule& rule) {
  return {{"kind", "bootstrap"},
          {"k", rule.k},
          {"resamples", rule.resamples},
          {"seed", rule.seed},
          {"floor", {{"m", rule.floor_m}, {"deg", rule.floor_deg}, {"points", rule.floor_points}}}};
}

ToleranceRule read_tolerance_rule(const JsonView& v) {
  v.expect_object();
  for (const auto& [key, _] : v.json().items())
    if (key != "kind" && key != "k" && key != "resamples" && key != "seed" && key != "floor")
      v.at(key).fail("unknown field (expected kind, k, resamples, seed, floor)");
  if (v.at("kind").as_string() != "bootstrap")
    v.at("kind").fail("unknown tolerance rule (this csrd knows \"bootstrap\")");
  ToleranceRule r;
  if (v.has("k")) {
    r.k = v.at("k").as_number();
    if (!(r.k > 0)) v.at("k").fail("must be > 0");
  }
  if (v.has("resamples")) {
    r.resamples = v.at("resamples").as_int();
    if (r.resamples < 2 || r.resamples > kMaxBootstrapResamples)
      v.at("resamples").fail("out of range [2, " + std::to_string(kMaxBootstrapResamples) + "]");
  }
  if (v.has("seed")) {
    const int seed = v.at("seed").as_int();
    if (seed < 0) v.at("seed").fail("must be >= 0");
    r.seed = static_cast<uint64_t>(seed);
  }
  if (v.has("floor")) {
    const JsonView f = v.at("floor");
    f.expect_object();
    for (const auto& [unit, _] : f.json().items()) {
      const double x = f.at(unit).as_number();
      if (!(x >= 0)) f.at(unit).fail("floor must be a number >= 0");
      if (unit == "m")
        r.floor_m = x;
      else if (unit == "deg")
        r.floor_deg = x;
      else if (unit == "points")
        r.floor_points = x;
      else
        f.at(unit).fail("unknown unit (expected m, deg, points)");
    }
  }
  return r;
}

}  // namespace csrd
