// csrd bench / regress: from a preset and a seed to a leaderboard and report folder, and
// the regression check against a committed baseline.
#include <tbb/global_control.h>

#include <cstdio>
#include <ctime>
#include <iostream>
#include <memory>

#include "cli/command_registry.h"
#include "core/error.h"
#include "generator/detector_model.h"
#include "suite/bench.h"
#include "suite/regression.h"

namespace csrd::cli {
namespace {

std::unique_ptr<tbb::global_control> thread_limit(int threads) {
  if (threads <= 0) return nullptr;
  return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                               threads);
}

struct BenchArgs {
  BenchRequest request;
  int frames = 0;
  uint64_t seed = 0;
  std::string methods, out = "out/bench", cache, dataset, split = "test";
  std::vector<std::string> preds;
  int threads = 0;
};

void add_bench(CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  CLI::App* c = app.add_subcommand(
      "bench", "Generate (or reuse), detect, run methods, evaluate: leaderboard + report.html");
  c->footer(
      "Stages are cached under --cache (datasets by their id; detections and predictions by a\n"
      "key of their inputs and of this csrd build), so a re-run with the same arguments reuses\n"
      "them and prints the same numbers. The report folder holds leaderboard.md/.csv/.json\n"
      "(paper rows beside the measured rows), methods/<name>/metrics.json + curves, figures/\n"
      "(BEV and FPV of a few frames), bench.json (stages, timings) and report.html (one file,\n"
      "interactive charts with their plotting libraries inlined, opens offline in a "
      "browser).\n\nExamples:\n"
      "  csrd bench --preset csrd2 --set splits.train=0 --set splits.test=30 --out out/bench\n"
      "  csrd bench --preset csrd5 --methods bevsee,csrd-consensus --pred mine=my_pred.json\n");
  c->add_option("--preset", a->request.preset, "Scene preset (csrd2, csrd5, ...) or JSON file")
      ->capture_default_str();
  c->add_option("--scene", a->request.scene_file, "User scene file overlaying the preset");
  c->add_option("--set", a->request.set, "Config override, e.g. --set image.width=512");
  c->add_option("--frames", a->frames, "Frames in all (the preset's train/test proportions)")
      ->check(CLI::PositiveNumber);
  c->add_option("--seed", a->seed, "Dataset seed (default: the preset's)");
  c->add_option("--dataset", a->dataset, "Use this existing dataset instead of generating one");
  c->add_option("--detector", a->request.detector, "Detector model: " + detector_models_help())
      ->capture_default_str();
  c->add_option("--detector-set", a->request.detector_set,
                "Detector parameter override, e.g. --detector-set sigma_height_frac=0.02");
  c->add_option("--methods", a->methods,
                "Comma-separated bundled methods (default: all; `csrd register --list-methods`)");
  c->add_option("--pred", a->preds,
                "A submission to score beside the methods: NAME=FILE (repeatable). It must "
                "use the bench's detections (path printed in bench.json)");
  c->add_option("--split", a->split, "Split to score (train, test, all)")->capture_default_str();
  c->add_option("--out", a->out, "Report folder")->capture_default_str();
  c->add_option("--cache", a->cache, "Stage cache (default $CSRD_CACHE_DIR or ~/.cache/csrd)");
  c->add_option("--figures", a->request.figure_frames, "Frames drawn as BEV/FPV figures")
      ->capture_default_str();
  add_threads_option(*c, a->threads);
  c->callback([a, c] {
    BenchRequest r = a->request;
    if (c->count("--frames")) r.frames = a->frames;
    if (c->count("--seed")) r.seed = a->seed;
    r.split = a->split;
    r.methods = split_comma_list(a->methods);
    for (const auto& p : a->preds) r.user_predictions.insert(parse_named_file(p, "--pred"));
    r.out = a->out;
    r.cache = a->cache;
    r.dataset = a->dataset;
    const auto limit = thread_limit(a->threads);
    const BenchResult res = run_bench(r);
    std::cout << res.leaderboard_console << "\n" << stage_table(res.stages) << "\n";
    std::cout << "leaderboard: " << res.leaderboard_markdown.string()
              << " (csv: " << res.leaderboard_csv.string() << ")\n";
    std::cout << "report: " << res.report_html.string() << "\n";
  });
}

struct RegressArgs {
  std::vector<std::string> baselines;
  std::string out = "out/regress", cache, reason;
  bool update = false, all = false;
  int threads = 0;
};

std::string today_utc() {
  const std::time_t t = std::time(nullptr);
  char b[32];
  std::strftime(b, sizeof(b), "%Y-%m-%d", std::gmtime(&t));
  return b;
}

void add_regress(CLI::App& app) {
  auto a = std::make_shared<RegressArgs>();
  CLI::App* c = app.add_subcommand(
      "regress", "Re-run the benchmark of a committed baseline and fail if a metric got worse");
  c->footer(
      "Exit codes: 0 = every checked metric is within its tolerance (or better); 1 = at least\n"
      "one metric is worse than the baseline by more than its tolerance, or went missing\n"
      "(the table names them); 2 = bad input (baseline file, arguments); 3 = internal error.\n\n"
      "When a metric moved, the report first says which stage's bytes differ from the\n"
      "baseline's fingerprints: the dataset (different data), the detections, or the\n"
      "predictions of which methods (changed code), with both machines' CPU levels.\n\n"
      "--update --reason \"...\" rewrites the baseline's metrics with the measured ones,\n"
      "recomputes every method's tolerances (k x bootstrap standard deviation over the\n"
      "frames, with a floor; the baseline's tolerance_rule), stores the fingerprints and\n"
      "appends {date, reason, dataset id, what changed} to its history; exit 0.\n\n"
      "Example: csrd regress --baseline baselines/csrd2-small.json --baseline "
      "baselines/csrd5-small.json");
  c->add_option("--baseline", a->baselines, "Baseline file (repeatable)")->required();
  c->add_option("--out", a->out, "Folder for the bench reports (one per baseline)")
      ->capture_default_str();
  c->add_option("--cache", a->cache, "Stage cache (default $CSRD_CACHE_DIR or ~/.cache/csrd)");
  c->add_flag("--update", a->update, "Rewrite the baseline with the measured metrics");
  c->add_option("--reason", a->reason, "Why the baseline changes (required with --update)");
  c->add_flag("--all", a->all, "Show every checked metric, not only those that moved");
  add_threads_option(*c, a->threads);
  c->callback([a] {
    if (a->update && a->reason.empty())
      throw InputError("command line", "--reason", "--update needs --reason \"why\"");
    // All baselines are read (and so validated) before any benchmark runs.
    std::vector<RegressionBaseline> baselines;
    for (const auto& f : a->baselines) baselines.push_back(read_baseline(f));
    const auto limit = thread_limit(a->threads);
    bool failed = false;
    for (size_t i = 0; i < baselines.size(); ++i) {
      RegressionBaseline& b = baselines[i];
      BenchRequest r = bench_request_of(b);
      r.out = std::filesystem::path(a->out) / b.name;
      r.cache = a->cache;
      const BenchResult res = run_bench(r);
      BaselineMeasurement m;
      m.dataset_id = res.dataset_id;
      m.metrics = measured_metrics(res);
      m.fingerprints = bench_fingerprints(res);
      const RegressionReport rep =
          compare_to_baseline(b, m.metrics, m.dataset_id, &*m.fingerprints);
      std::cout << "== " << b.name << " (" << a->baselines[i] << ")\n"
                << regression_table(rep, a->all) << "report: " << res.report_html.string() << "\n";
      if (a->update) {
        // The spread is only needed for new tolerances (a bootstrap per method).
        m.spreads = metric_spreads(res, b.tolerance_rule.value_or(ToleranceRule{}));
        update_baseline(b, m, a->reason, today_utc());
        write_baseline(a->baselines[i], b);
        std::cout << "updated " << a->baselines[i] << "\n";
      } else {
        failed |= rep.failed();
      }
    }
    if (failed) throw CLI::RuntimeError(1);
  });
}

const RegisterCommands registration([](CLI::App& app) {
  add_bench(app);
  add_regress(app);
});

}  // namespace
}  // namespace csrd::cli
