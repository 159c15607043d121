// Regression baselines (eval/README.md): a committed file naming a small fixed benchmark
// (preset, seed, overrides, detector, methods), the metrics it gave, a tolerance per
// method and metric (from the metric's bootstrap spread, suite/tolerance_rule.h), the
// fingerprints of the stages that made them (suite/fingerprints.h) and the history of
// every update with its reason. `csrd regress` re-runs the benchmark and fails when a
// metric got worse by more than its tolerance; when a metric moved it first says whether
// the data or the code changed.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/json_io.h"
#include "suite/bench.h"
#include "suite/fingerprints.h"
#include "suite/tolerance_rule.h"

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
  Split split = "test";
  // Absolute tolerances (in the metric's unit: m, deg or percentage points); only metrics
  // with a tolerance are checked. Per method (method -> metric -> value, what --update
  // writes) first, else the same for every method (metric -> value: format 1's flat map,
  // or a number in a hand-written file).
  MethodMetrics method_tolerances;
  std::map<std::string, double> tolerances;
  // How --update computes method_tolerances; empty in format-1 files (fixed tolerances).
  std::optional<ToleranceRule> tolerance_rule;
  std::string dataset_id;  // the dataset the metrics were measured on
  // Of the run the metrics were measured on; empty in files recorded before csrd kept them.
  std::optional<BenchFingerprints> fingerprints;
  MethodMetrics metrics;
  Json history = Json::array();  // [{date, reason, dataset_id, build, machine, changed}]
};

// The tolerance of (method, metric): the method's own, else the one for every method;
// empty = not checked.
std::optional<double> tolerance_for(const RegressionBaseline& baseline, const std::string& method,
                                    const std::string& metric);

// Reads format 1 (flat tolerances, no fingerprints) and format 2; writes format 2.
RegressionBaseline read_baseline(const std::filesystem::path& path);
// The same for a parsed document; `file` names it in errors.
RegressionBaseline baseline_from_json(const Json& json, const std::string& file);
void write_baseline(const std::filesystem::path& path, const RegressionBaseline& baseline);

BenchRequest bench_request_of(const RegressionBaseline& baseline);

// The metrics of each method of a bench run (from its metrics.json).
MethodMetrics measured_metrics(const BenchResult& result);

// Bootstrap standard deviation of every metric of each method of a bench run, over its
// evaluated frames, with the rule's resamples and seed (eval/bootstrap.h).
MethodMetrics metric_spreads(const BenchResult& result, const ToleranceRule& rule);

enum class ChangeStatus { kSame, kBetter, kWithinTolerance, kWorse, kMissing, kNew };
const char* change_status_name(ChangeStatus s);

struct MetricChange {
  std::string method, metric;
  double baseline = 0, measured = 0, delta = 0, tolerance = 0;
  ChangeStatus status = ChangeStatus::kSame;
};

struct RegressionReport {
  std::string baseline_dataset_id, measured_dataset_id;
  // Which stage's bytes differ from the baseline's; empty when the caller gave no
  // fingerprints of this run.
  std::optional<InputsDiagnosis> inputs;
  std::vector<MetricChange> changes;  // every tracked metric of every method
  int worse = 0, better = 0, within = 0, same = 0, missing = 0;
  bool failed() const { return worse > 0 || missing > 0; }
  bool moved() const;  // some checked metric is not the same as the baseline's
};

// Higher-is-better except averages (lower_is_better). NaN on both sides is "same"; a
// metric that was finite and is now NaN (or a method that vanished) is "missing" and
// fails the check.
// With `fingerprints` (of the run that measured `measured`) the report also carries the
// inputs diagnosis against the baseline's fingerprints.
RegressionReport compare_to_baseline(const RegressionBaseline& baseline,
                                     const MethodMetrics& measured,
                                     const std::string& measured_dataset_id,
                                     const BenchFingerprints* fingerprints = nullptr);

// Readable table of the metrics that moved (all rows with `all`), worst first, and a
// one-line verdict. When a metric moved, the inputs diagnosis comes first: whether the
// dataset, the detections or which methods' predictions differ from the baseline's.
std::string regression_table(const RegressionReport& report, bool all = false);

// What an update records of a bench run.
struct BaselineMeasurement {
  std::string dataset_id;
  MethodMetrics metrics;
  MethodMetrics spreads;  // metric_spreads of the run (missing entries: the floor)
  std::optional<BenchFingerprints> fingerprints;
};

// Rewrites the baseline's metrics with the measured ones (methods no longer in the
// benchmark are dropped), recomputes every method's tolerances from the spreads with
// the baseline's rule (the default rule for a format-1 file, whose flat tolerances go),
// stores the fingerprints and appends a history entry {date, reason, dataset_id,
// previous_dataset_id, build, machine, changed: "<method> <metric> a -> b", ...}.
void update_baseline(RegressionBaseline& baseline, const BaselineMeasurement& measurement,
                     const std::string& reason, const std::string& date);

}  // namespace csrd
