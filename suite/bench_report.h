// report.html of a bench run: one self-contained file that opens offline (Vega-Lite charts
// with the plotting libraries inlined, suite/report_scripts.h; data embedded as JSON; FPV
// sheets as JPEG data URIs): sortable leaderboard (paper rows apart from measured rows),
// every method's accuracy-vs-threshold curves and per-frame errors (hover for frame and
// method, click a legend entry to show or hide a method, click a frame to open it), the
// BEV of a frame drawn from its truth and each method's prediction, its first-person views
// with the detections coloured by that method's predicted subjects, the static FPV sheets,
// the dataset statistics and the stage timings. Without the libraries the tables remain.
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include "eval/leaderboard.h"
#include "suite/bench.h"

namespace csrd {

// "data:<mime>;base64,..." of some bytes.
std::string data_uri(const std::string& bytes, const std::string& mime);

// Escapes &, <, >, " for HTML text and attributes.
std::string html_escape(const std::string& text);

// The leaderboard as an HTML table (paper rows, then measured rows; NaN as "-").
std::string leaderboard_html(const Leaderboard& board);

// The report's embedded data: board, methods, curves, per-frame errors, BEVs of the
// drill-down frames (the first 20 predicted, each method's 2 worst by camera position),
// their first-person images (at most 60) with the detections, FPV sheets of figures_dir,
// stages.
// `data` is the evaluation's (annotations, detections, sidecar ids, manifest).
Json report_data(const BenchResult& result, const Leaderboard& board, const EvalData& data,
                 const std::string& command, const std::filesystem::path& figures_dir);

void write_bench_report_html(const BenchResult& result, const Leaderboard& board,
                             const EvalData& data, const std::string& command,
                             const std::filesystem::path& figures_dir,
                             const std::filesystem::path& html);

}  // namespace csrd
