// Regression baselines (metrics.md §7): a committed file naming a small fixed benchmark
// (preset, seed, overrides, detector, methods), the metrics it gave, a tolerance per
// metric and the history of every update with its reason. `csrd regress` re-runs the
// benchmark and fails when a metric got worse by more than its tolerance.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/json_io.h"
#include "suite/bench.h"

namespace csrd {

using MethodMetrics =
    std::map<std::string, std::map<std::string, double>>;  // method -> name -> value

struct RegressionBaseline {
  std::string name;
  std::string description;
  // The benchmark: bench request fields (out and cache are chosen at run time).
  std::string preset = "csrd2";
  std::vector<std::string> set;
  std::optional<uint64_t> seed;
  std::string detector = "pifpaf";
  std::vector<std::string> methods;
  // Users' own submissions scored beside the methods: name -> predictions file (relative
  // paths from the working directory). They must be made on the bench's dataset and
  // detections (see docs/ci.md).
  std::map<std::string, std::string> submissions;
  std::string split = "test";
  // Absolute tolerance per metric (in the metric's unit: m, deg or percentage points);
  // only metrics listed here are checked.
  std::map<std::string, double> tolerances;
  std::string dataset_id;  // the dataset the metrics were measured on
  MethodMetrics metrics;
  Json history = Json::array();  // [{date, reason, dataset_id, build, changed}]
};

RegressionBaseline read_baseline(const std::filesystem::path& path);
void write_baseline(const std::filesystem::path& path, const RegressionBaseline& baseline);

BenchRequest bench_request_of(const RegressionBaseline& baseline);

// Tolerances a new baseline starts with: 0.25 m for position averages, 2 deg for
// orientation averages, 2.5 points for rates, 1.5 points for GeoSim.
double default_tolerance(const std::string& metric);

// The metrics of each method of a bench run (from its metrics.json).
MethodMetrics measured_metrics(const BenchResult& result);

enum class ChangeStatus { kSame, kBetter, kWithinTolerance, kWorse, kMissing, kNew };
const char* change_status_name(ChangeStatus s);

struct MetricChange {
  std::string method, metric;
  double baseline = 0, measured = 0, delta = 0, tolerance = 0;
  ChangeStatus status = ChangeStatus::kSame;
};

struct RegressionReport {
  std::string baseline_dataset_id, measured_dataset_id;
  std::vector<MetricChange> changes;  // every tracked metric of every method
  int worse = 0, better = 0, within = 0, same = 0, missing = 0;
  bool failed() const { return worse > 0 || missing > 0; }
};

// Higher-is-better except averages (lower_is_better). NaN on both sides is "same"; a
// metric that was finite and is now NaN (or a method that vanished) is "missing" and
// fails the check.
RegressionReport compare_to_baseline(const RegressionBaseline& baseline,
                                     const MethodMetrics& measured,
                                     const std::string& measured_dataset_id);

// Readable table of the metrics that moved (all rows with `all`), worst first, and a
// one-line verdict.
std::string regression_table(const RegressionReport& report, bool all = false);

// Rewrites the baseline's metrics with the measured ones and appends a history entry
// {date, reason, dataset_id, build, changed: "<method> <metric> a -> b", ...}.
void update_baseline(RegressionBaseline& baseline, const MethodMetrics& measured,
                     const std::string& dataset_id, const std::string& reason,
                     const std::string& date);

}  // namespace csrd
