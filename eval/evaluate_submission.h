// `csrd eval` as a library call: score a submission and write its report folder. The
// CLI and `csrd bench` both go through it, so a report has one shape.
#pragma once

#include <filesystem>
#include <vector>

#include "core/json_io.h"
#include "eval/evaluation.h"
#include "eval/metrics_report.h"

namespace csrd {

struct EvalRequest {
  EvalPaths paths;
  EvalOptions options;
  ReportOptions report;
  std::filesystem::path out;  // report folder (metrics.json, metrics.csv, ...)
  bool curves = false;        // also accuracy-vs-threshold curves (curves_*.png, curves.csv)
};

struct SubmissionReport {
  EvalResult result;
  Json metrics;                              // what metrics.json holds
  std::vector<std::filesystem::path> files;  // every file written, in order
};

// Reads and validates request.paths (nothing is written when that fails), then scores
// and writes the report.
SubmissionReport evaluate_submission(const EvalRequest& request);
// Scores data that passed validate_eval_data (request.paths is not read again).
SubmissionReport evaluate_submission(const EvalData& data, const EvalRequest& request);

// Replaces data's submission with the one in `predictions` and validates it against the
// loaded dataset and detections: scoring many submissions reads the dataset once.
void swap_predictions(EvalData& data, const std::filesystem::path& predictions, const Split& split);

}  // namespace csrd
