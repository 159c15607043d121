// csrd eval / metrics / leaderboard / viz / stats: scoring a submission, the metric
// catalog, the leaderboards beside the paper's numbers, figures of a frame, and a
// dataset's statistics beside the paper's.
#include <algorithm>
#include <iostream>
#include <sstream>

#include "cli/command_registry.h"
#include "core/error.h"
#include "core/json_io.h"
#include "core/output_paths.h"
#include "eval/dataset_statistics.h"
#include "eval/detection_statistics.h"
#include "eval/evaluate_submission.h"
#include "eval/evaluation.h"
#include "eval/leaderboard.h"
#include "eval/metrics_report.h"
#include "eval/plots.h"

namespace csrd::cli {
namespace {

struct EvalArgs {
  std::string dataset, detections, detections_gt, pred, split = "test", protocol = "all", out;
  bool per_frame = false, per_pair = false, curves = false;
  double gate_m = kMatchGateM;
};

void add_input_options(CLI::App* c, EvalArgs& a) {
  c->add_option("--dataset", a.dataset, "Dataset folder (holds dataset.json and frames/)")
      ->required();
  c->add_option("--detections", a.detections,
                "Detections the method used: detections.jsonl or a folder of <frame>.json")
      ->required();
  c->add_option("--detections-gt", a.detections_gt,
                "Id sidecar of the detections (default: <detections>_gt beside them)");
  c->add_option("--pred", a.pred, "Submission (predictions.json, format in eval/README.md)")
      ->required();
}

EvalPaths paths_of(const EvalArgs& a) { return {a.dataset, a.detections, a.detections_gt, a.pred}; }

// The report folder must not be, or lie inside, anything eval reads.
void check_report_folder(const std::filesystem::path& out, const EvalArgs& a) {
  const bool folder = std::filesystem::is_directory(a.detections);
  check_outputs_avoid_inputs(
      {{out, "--out"}},
      {{a.dataset, "--dataset", InputKind::kDataset},
       {a.detections, "--detections", folder ? InputKind::kFolder : InputKind::kFile},
       {a.detections_gt, "--detections-gt", InputKind::kFile},
       {a.pred, "--pred", InputKind::kFile}});
}

std::string eval_command_line(const EvalArgs& a) {
  std::ostringstream c;
  c << "csrd eval --dataset " << a.dataset << " --detections " << a.detections;
  if (!a.detections_gt.empty()) c << " --detections-gt " << a.detections_gt;
  c << " --pred " << a.pred << " --split " << a.split << " --protocol " << a.protocol;
  if (a.gate_m != kMatchGateM) c << " --gate " << a.gate_m;
  return c.str();
}

void run_eval(const EvalArgs& a) {
  if (!(a.gate_m > 0)) throw InputError("command line", "--gate", "must be positive");
  EvalRequest r;
  r.paths = paths_of(a);
  r.options.split = a.split;
  r.options.protocol = parse_protocol(a.protocol);
  r.options.match_gate_m = a.gate_m;
  r.report.per_frame = a.per_frame;
  r.report.per_pair = a.per_pair;
  r.report.command = eval_command_line(a);
  r.curves = a.curves;
  r.out = a.out;
  if (r.out.empty()) {
    const std::filesystem::path p(a.pred);
    r.out = p.parent_path() / (p.stem().string() + "_eval");
  }
  check_report_folder(r.out, a);
  const SubmissionReport report = evaluate_submission(r);
  std::cout << metrics_table(report.result) << "\n";
  for (const auto& f : report.files) std::cout << "wrote " << f.string() << "\n";
}

void add_eval(CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  CLI::App* c = app.add_subcommand(
      "eval", "Score a submission against a dataset (cameras, subjects, association, CSRD-R)");
  c->footer(
      "Metrics (eval/README.md): camera registration Cam.Pos/Ori (Avg, @0.5/1/1.5 m, "
      "@5/10/15 deg, coverage),\nsubject registration under the `id` protocol (the paper's) "
      "and the strict `match` protocol\n(Hungarian, 2 m gate, precision/recall/F1, MODA), "
      "association Precision/Recall/F1 (frame mean\nand pooled), CSRD-R geometric similarity. "
      "The submission is validated first; any error names\nthe frame and field, exits with "
      "code 2 and writes nothing.\n\nWrites <out>/metrics.json, metrics.csv (and "
      "per_frame.csv, per_pair.csv, curves_*.png on request).");
  add_input_options(c, *a);
  c->add_option("--split", a->split, "Split to score: train, test or all")->capture_default_str();
  c->add_option("--protocol", a->protocol, "Subject protocol(s) to report: id, match or all")
      ->check(CLI::IsMember({"id", "match", "all"}))
      ->capture_default_str();
  c->add_option("--gate", a->gate_m, "Match protocol gate in meters")->capture_default_str();
  c->add_option("--out", a->out, "Output folder (default: <pred stem>_eval beside the submission)");
  c->add_flag("--per-frame", a->per_frame, "Also write per_frame.csv and per-frame metrics");
  c->add_flag("--per-pair", a->per_pair, "Also write the per-view-pair breakdown (per_pair.csv)");
  c->add_flag("--curves", a->curves,
              "Also draw accuracy-vs-threshold curves (curves_position.png, "
              "curves_orientation.png, curves.csv)");
  c->callback([a] { run_eval(*a); });
}

struct BoardArgs {
  std::string board = "csrd2", sort, format = "md", add, name, command, import_paper, write,
              columns, dataset, paste_into, check;
  bool dry_run = false, no_commands = false, supersede = false, table_only = false;
};

void run_leaderboard(const BoardArgs& a) {
  if (!a.paste_into.empty() || !a.check.empty()) {
    const std::string path = a.paste_into.empty() ? a.check : a.paste_into;
    const std::string text = read_file_bytes(path);
    const std::string pasted = paste_leaderboards(text, path, [](const std::string& board) {
      return read_leaderboard(leaderboard_path(board));
    });
    if (!a.check.empty()) {
      if (pasted != text)
        throw InputError(path, "generated table",
                         "stale: run `csrd leaderboard --paste-into " + path + "`");
      std::cout << path << ": generated tables are current\n";
      return;
    }
    if (pasted != text) write_file_atomic(path, pasted);
    std::cout << (pasted != text ? "updated " : "unchanged ") << path << "\n";
    return;
  }
  Leaderboard b;
  std::filesystem::path file = leaderboard_path(a.board);
  if (!a.import_paper.empty()) {
    b = leaderboard_from_paper_results(read_json_file(a.import_paper), a.board);
    file = a.write.empty() ? file : std::filesystem::path(a.write);
  } else {
    b = read_leaderboard(file);
  }
  if (!a.add.empty()) {
    if (a.name.empty()) throw InputError("command line", "--name", "--add needs --name");
    add_measured_row(b, read_json_file(a.add), a.name, a.command, a.add, a.supersede);
  } else if (a.supersede) {
    throw InputError("command line", "--supersede", "needs --add");
  }
  LeaderboardView view;
  view.sort_metric = a.sort;
  view.columns = split_comma_list(a.columns);
  view.commands = !a.no_commands;
  view.table_only = a.table_only;
  view.dataset = a.dataset;
  std::cout << (a.format == "csv"       ? leaderboard_csv(b, view)
                : a.format == "console" ? leaderboard_console(b)
                                        : leaderboard_markdown(b, view));
  if ((!a.add.empty() || !a.import_paper.empty()) && !a.dry_run) {
    write_leaderboard(file, b);
    std::cerr << "wrote " << file.string() << "\n";
  }
}

void add_leaderboard(CLI::App& app) {
  auto a = std::make_shared<BoardArgs>();
  CLI::App* c = app.add_subcommand(
      "leaderboard", "Print a leaderboard (paper rows + rows measured by csrd), add a row");
  c->footer(
      "Boards: csrd2 (2 views: paper Tables 1-3) and csrd5 (5 views: paper Table 4), kept in\n"
      "eval/leaderboards/. Paper rows are the published numbers on the original CSRD data and "
      "are\nalways shown apart from rows measured by csrd.\n\nExamples:\n"
      "  csrd leaderboard --board csrd2 --sort Cam.Pos@1\n"
      "  csrd leaderboard --board csrd2 --add out/metrics.json --name my-method\n"
      "  csrd leaderboard --board csrd5 --import-paper paper-results.json   (rebuild paper rows)");
  c->add_option("--board", a->board, "csrd2, csrd5 or a leaderboard .json file")
      ->capture_default_str();
  c->add_option("--sort", a->sort,
                "Sort each section by this metric column (Avg: ascending, rates: descending)");
  c->add_option("--format", a->format,
                "Output format: md, csv, or console (the headline columns in 120 characters)")
      ->check(CLI::IsMember({"md", "csv", "console"}))
      ->capture_default_str();
  c->add_option("--add", a->add, "metrics.json of `csrd eval` to add as a measured row");
  c->add_option("--name", a->name, "Method name of the added row");
  c->add_option("--command", a->command,
                "Command that made the numbers (default: the one recorded in metrics.json)");
  c->add_option("--columns", a->columns,
                "Comma-separated metric columns to show (default: all of the board's)");
  c->add_flag("--no-commands", a->no_commands,
              "Do not list the measured rows' commands under the Markdown table");
  c->add_flag("--dry-run", a->dry_run, "Show the board with the new row but do not save it");
  c->add_flag("--supersede", a->supersede,
              "With --add: also remove the method's measured rows on other datasets");
  c->add_flag("--table-only", a->table_only,
              "One Markdown table (paper rows, then measured rows), no headings");
  c->add_option("--dataset", a->dataset, "Show only the measured rows of this dataset id");
  c->add_option("--paste-into", a->paste_into,
                "Rewrite the generated tables of a document (<!-- csrd leaderboard --board B "
                "[--columns ..] [--dataset ID] --> ... <!-- end csrd leaderboard -->)");
  c->add_option("--check", a->check,
                "Exit with an error when a document's generated tables are stale");
  c->add_option("--import-paper", a->import_paper,
                "Rebuild the board's paper rows from a paper-results.json (drops measured rows)");
  c->add_option("--write", a->write, "With --import-paper: file to write (default: the board)");
  c->callback([a] { run_leaderboard(*a); });
}

struct VizArgs {
  EvalArgs eval;
  int frame = -1;
  std::string out = "viz";
  bool curves = false;
};

void run_viz(const VizArgs& a) {
  const DatasetManifest m = read_dataset_manifest(a.eval.dataset);
  const ManifestFrame* mf = m.find_frame(a.frame);
  if (!mf)
    throw InputError("command line", "--frame",
                     "frame " + std::to_string(a.frame) + " is not in the dataset");
  EvalOptions o;
  o.split = mf->split;  // the frame's split, so only that split must be covered
  check_report_folder(a.out, a.eval);
  const EvalData data = load_eval_data(paths_of(a.eval), o.split);
  const EvalResult result = evaluate(data, o);
  auto files = write_frame_figures(data, result, a.frame, a.eval.dataset, a.out);
  if (a.curves) {
    const auto c = write_accuracy_curves(result, a.out);
    files.insert(files.end(), c.begin(), c.end());
  }
  for (const auto& f : files) std::cout << "wrote " << f.string() << "\n";
}

void add_viz(CLI::App& app) {
  auto a = std::make_shared<VizArgs>();
  CLI::App* c = app.add_subcommand(
      "viz", "Draw a frame: BEV of true vs predicted, FPV overlays, contact sheet");
  c->footer(
      "bev_<frame>.png: the reference view's ego BEV (x forward = up, y left = left), metre "
      "grid,\ntrue cameras/subjects in grey-green, predicted in colour, FOV wedges, facing "
      "arrows, lines\nfrom each predicted subject to its matched truth (match protocol).\n"
      "fpv_<frame>_view<k>.png: detections (box + skeleton) coloured by predicted subject, on "
      "the\nimage when images/view<k>/<frame>.jpg|png exists, else on a grey canvas.\n"
      "sheet_<frame>.png: all views side by side. --curves: accuracy-vs-threshold curves of "
      "the\nframe's split.");
  add_input_options(c, a->eval);
  c->add_option("--frame", a->frame, "Frame number")->required();
  c->add_option("--out", a->out, "Output folder")->capture_default_str();
  c->add_flag("--curves", a->curves, "Also draw the accuracy-vs-threshold curves of the split");
  c->callback([a] { run_viz(*a); });
}

void add_stats(CLI::App& app) {
  struct Args {
    std::string dir, split = "all", json, detections, against;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "stats",
      "Statistics of a dataset's annotations beside the paper's dataset table: images, "
      "annotations per image, subjects per frame, people seen in k views and shared per view "
      "pair, visible-box heights and fractions, distances, camera baselines and angles");
  cmd->add_option("DIR", a->dir, "Dataset folder")->required();
  cmd->add_option("--split", a->split, "Frames of this split (all, train, test)")
      ->capture_default_str();
  cmd->add_option("--json", a->json, "Also write the statistics as JSON to this file");
  cmd->add_option("--detections", a->detections,
                  "Instead: statistics of these detections (id sidecar beside) against the "
                  "dataset's ground truth: recall by size, visibility and crowding, left/right "
                  "swaps by facing, keypoint errors, dropped joints, false positives");
  cmd->add_option("--against", a->against,
                  "With --detections: a second detections file, printed beside the first");
  cmd->callback([a] {
    if (!a->against.empty() && a->detections.empty())
      throw InputError("command line", "--against", "needs --detections");
    auto sidecar = [](const std::string& f) {
      return f.empty() ? std::filesystem::path() : default_detection_ids_path(f);
    };
    check_outputs_avoid_inputs({{a->json, "--json", /*beside_dataset=*/true}},
                               {{a->dir, "DIR", InputKind::kDataset},
                                {a->detections, "--detections", InputKind::kFile},
                                {sidecar(a->detections), "--detections (its id sidecar)"},
                                {a->against, "--against", InputKind::kFile},
                                {sidecar(a->against), "--against (its id sidecar)"}});
    if (!a->detections.empty()) {
      const DatasetManifest manifest = read_dataset_manifest(a->dir);
      const std::vector<FrameAnnotation> frames = read_split_frames(a->dir, manifest, a->split);
      std::vector<DetectionStatistics> columns;
      Json all = Json::array();
      for (const std::string& file : {a->detections, a->against}) {
        if (file.empty()) continue;
        const DetectionSet dets = read_detections(file);
        const DetectionIdSet ids = read_detection_ids(default_detection_ids_path(file));
        columns.push_back(detection_statistics(frames, dets, ids, file));
        all.push_back(to_json(columns.back()));
      }
      std::cout << detection_statistics_table(columns);
      if (!a->json.empty()) write_json_atomic(a->json, all);
      return;
    }
    const DatasetStatistics s = dataset_statistics(a->dir, a->split);
    std::cout << statistics_text(s);
    if (!a->json.empty()) write_json_atomic(a->json, to_json(s));
  });
}

void add_metrics(CLI::App& app) {
  auto paste_into = std::make_shared<std::string>();
  CLI::App* c = app.add_subcommand(
      "metrics", "List every metric csrd reports: name, unit, direction, source, what it measures");
  c->add_option("--paste-into", *paste_into,
                "Re-paste the table into a document's <!-- csrd metrics --> block instead");
  c->callback([paste_into] {
    if (paste_into->empty()) {
      std::cout << metric_catalog_markdown();
      return;
    }
    const std::string text = read_file_bytes(*paste_into);
    const std::string pasted = paste_metric_catalog(text, *paste_into);
    if (pasted != text) write_file_atomic(*paste_into, pasted);
    std::cout << (pasted != text ? "updated " : "unchanged ") << *paste_into << "\n";
  });
}

RegisterCommands reg([](CLI::App& app) {
  add_eval(app);
  add_metrics(app);
  add_leaderboard(app);
  add_viz(app);
  add_stats(app);
});

}  // namespace
}  // namespace csrd::cli
