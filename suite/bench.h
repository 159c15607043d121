// `csrd bench`: one command from a preset and a seed to a leaderboard. Stages — dataset
// (generate, or reuse the cached dataset of the same id), detections, one registration
// run per method, evaluation, report — each cached under a key of everything it depends
// on, so a re-run with the same arguments recomputes nothing and gives the same numbers.
//
// suite/ is the one library that sees generator, pipeline and eval together; it only
// calls their public entry points (the CLI's commands), so a bench run is exactly the
// chain a user would type by hand.
#pragma once

#include "generator/detector_model.h"

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/json_io.h"
#include "core/split.h"
#include "eval/dataset_statistics.h"
#include "eval/evaluation.h"

namespace csrd {

struct BenchRequest {
  std::string preset = "csrd2";
  std::string scene_file;                        // optional user scene overlay
  std::vector<std::string> set;                  // config overrides ("image.width=512")
  std::optional<int> frames;                     // all frames of the preset when empty
  std::optional<uint64_t> seed;                  // the preset's when empty
  std::filesystem::path dataset;                 // use this existing dataset instead of generating
  std::string detector = kDefaultDetectorModel;  // simulated detector model
  std::vector<std::string> detector_set;         // detector parameter overrides
  std::vector<std::string> methods;              // bundled methods; empty = default_bench_methods()
  std::map<std::string, std::filesystem::path> user_predictions;  // --pred NAME=FILE
  Split split = "test";
  std::filesystem::path out;    // report folder
  std::filesystem::path cache;  // empty = default_bench_cache()
  int figure_frames = 2;        // frames drawn in BEV/FPV figures
  bool quiet = false;           // no progress lines on stderr
};

// The methods a bench runs unless told otherwise: the paper method, its ablations,
// csrd's improvement and the oracle upper bound.
std::vector<std::string> default_bench_methods();

// $CSRD_CACHE_DIR, else $XDG_CACHE_HOME/csrd, else ~/.cache/csrd, else ./.csrd-cache.
std::filesystem::path default_bench_cache();

// Identity of the running csrd executable (SHA-256 prefix of its bytes): any rebuild that
// changes the code changes it. Part of the cache keys of detections and predictions.
const std::string& bench_build_identity();

// Parses "NAME=FILE" (throws InputError naming --pred).
std::pair<std::string, std::filesystem::path> parse_named_file(const std::string& text,
                                                               const std::string& flag);

struct StageTiming {
  StageTiming() = default;
  explicit StageTiming(std::string name) : stage(std::move(name)) {}
  std::string stage;  // "dataset", "detect", "register bevsee", "eval bevsee", "report"
  double seconds = 0.0;
  bool cached = false;
  std::string detail;  // what was made or reused (path, counts)
};

struct MethodOutcome {
  std::string name;
  bool user = false;  // a --pred submission, not a bundled method
  std::filesystem::path predictions;
  Predictions predicted;  // the predictions file's contents
  EvalResult result;
  Json metrics;  // metrics.json of the method
  std::filesystem::path metrics_file;
};

struct BenchResult {
  std::string dataset_id;
  std::filesystem::path dataset_dir, detections, detection_ids;
  std::string build;  // bench_build_identity() of the csrd that ran it
  std::string board;  // leaderboard the measured rows were set beside
  std::vector<MethodOutcome> methods;
  std::vector<StageTiming> stages;
  std::filesystem::path leaderboard_markdown, leaderboard_csv, report_html, bench_json;
  std::string leaderboard_text;     // the Markdown tables (every column)
  std::string leaderboard_console;  // the headline columns, for a terminal
  // Statistics of the evaluated split's annotations beside the paper's dataset table.
  DatasetStatistics dataset_statistics;
  std::filesystem::path dataset_statistics_json;
};

// Runs every stage; throws InputError for bad requests (unknown preset/method, a --pred
// file that fails validation) before the report folder is written.
BenchResult run_bench(const BenchRequest& request);

// A text table of the stage timings (for the console and the README).
std::string stage_table(const std::vector<StageTiming>& stages);

}  // namespace csrd
