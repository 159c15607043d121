// Output of `csrd eval`: a table a person can read (the paper's column names),
// metrics.json (every number, counts, protocol, dataset id, method), CSV, and
// per-view-pair / per-frame breakdowns.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/json_io.h"
#include "eval/evaluation.h"
#include "eval/metric_catalog.h"

namespace csrd {

// Metric names and values in report order; NaN = not applicable (nothing to score).
// Rates are percent, positions meters, orientations degrees. Names: the paper's
// (Cam.Pos.Avg, Sub.Pos@1, Precision/Recall/F1 for association) plus csrd's own
// (Cam.Coverage, Match.*, Assoc.Pooled.*, GeoSim).
using MetricList = std::vector<std::pair<std::string, double>>;
MetricList flat_metrics(const EvalResult& result);

// Fixed-width text table; NaN cells as "-".
std::string format_text_table(const std::vector<std::string>& headers,
                              const std::vector<std::vector<std::string>>& rows);
std::string format_value(double v, int decimals = 2);

std::string metrics_table(const EvalResult& result);

struct ReportOptions {
  bool per_frame = false;
  bool per_pair = false;
  std::string command;   // how the numbers were made, kept in metrics.json
  std::string detector;  // what made the detections the method saw (metrics.json "detector")
};

Json metrics_json(const EvalResult& result, const ReportOptions& options);
std::string metrics_csv(const EvalResult& result);
std::string per_frame_csv(const EvalResult& result);
std::string per_pair_csv(const EvalResult& result);

// Writes metrics.json, metrics.csv and, on request, per_frame.csv / per_pair.csv into
// `dir` (created). Returns the files written.
std::vector<std::filesystem::path> write_metrics_report(const std::filesystem::path& dir,
                                                        const EvalResult& result,
                                                        const ReportOptions& options);

}  // namespace csrd
