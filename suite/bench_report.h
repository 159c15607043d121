// report.html of a bench run: one self-contained file (figures embedded as data URIs,
// no scripts, no server) with the leaderboard (paper rows apart from measured rows),
// the stage timings, every method's accuracy-vs-threshold curves and the BEV/FPV
// figures of a few frames.
#pragma once

#include <filesystem>
#include <string>

#include "eval/leaderboard.h"
#include "suite/bench.h"

namespace csrd {

// "data:image/png;base64,..." of a file's bytes.
std::string png_data_uri(const std::filesystem::path& png);

// Escapes &, <, >, " for HTML text and attributes.
std::string html_escape(const std::string& text);

// The leaderboard as an HTML table (paper rows, then measured rows; NaN as "-").
std::string leaderboard_html(const Leaderboard& board);

void write_bench_report_html(const BenchResult& result, const Leaderboard& board,
                             const std::string& command, const std::filesystem::path& figures_dir,
                             const std::filesystem::path& html);

}  // namespace csrd
