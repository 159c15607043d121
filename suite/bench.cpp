#include "suite/bench.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <set>
#include <sstream>

#include "core/cache_dir.h"
#include "core/dataset_files.h"
#include "core/error.h"
#include "core/output_paths.h"
#include "core/safe_name.h"
#include "core/sha256.h"
#include "detectors/real_detector.h"
#include "eval/evaluate_submission.h"
#include "eval/leaderboard.h"
#include "eval/metrics_report.h"
#include "eval/plots.h"
#include "generator/dataset_writer.h"
#include "generator/detector_model.h"
#include "generator/scene_config.h"
#include "pipeline/methods.h"
#include "pipeline/pipeline.h"
#include "pipeline/reid_network.h"
#include "suite/bench_report.h"
#include "suite/detect_dataset.h"
#include "suite/fingerprints.h"

namespace csrd {
namespace fs = std::filesystem;

std::vector<std::string> default_bench_methods() {
  // Every bundled method, the oracles last (upper bounds, not competitors).
  std::vector<std::string> names, oracles;
  for (const std::string& n : method_names())
    (n.rfind("oracle-", 0) == 0 ? oracles : names).push_back(n);
  names.insert(names.end(), oracles.begin(), oracles.end());
  return names;
}

fs::path default_bench_cache() { return default_cache_dir(); }

std::pair<std::string, fs::path> parse_named_file(const std::string& text,
                                                  const std::string& flag) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw InputError("command line", flag, "expected NAME=FILE, got '" + text + "'");
  // NAME becomes the submission's report folder.
  check_safe_name(text.substr(0, eq), "command line", flag);
  return {text.substr(0, eq), fs::path(text.substr(eq + 1))};
}

// Identity of the code that computes the cached stages: the running executable's bytes.
// Any rebuild that changes the code invalidates detections and predictions (datasets are
// keyed by their id, which carries the generator version, as the format promises).
const std::string& bench_build_identity() {
  static const std::string id = [] {
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (ec || !fs::exists(exe)) return std::string("unknown-build-") + CSRD_VERSION;
    return sha256_file_hex(exe).substr(0, 16);
  }();
  return id;
}

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string key_of(const Json& j) { return sha256_hex(dump_json(j)).substr(0, 12); }

bool stage_done(const fs::path& dir) { return fs::exists(dir / "stage.json"); }

void mark_done(const fs::path& dir, const Json& info) {
  write_json_atomic(dir / "stage.json", info);
}

std::string file_sha_or_missing(const fs::path& p) {
  return fs::exists(p) ? sha256_file_hex(p) : std::string("missing");
}

// A dataset folder holds the complete dataset of `id`: manifest readable, same id, images,
// every frame (the manifest's own completeness) and every listed file present.
bool dataset_complete(const fs::path& root, const std::string& id) {
  if (!fs::exists(root / "dataset.json")) return false;
  try {
    const DatasetManifest m = read_dataset_manifest(root);
    if (m.dataset_id != id || !m.has_images || !m.complete()) return false;
    for (const ManifestFrame& f : m.frames)
      for (const auto& [rel, sha] : f.files_sha256)
        if (!fs::exists(root / rel)) return false;
    return true;
  } catch (const InputError&) {
    return false;
  }
}

// The leaderboard a dataset's rows belong beside: the preset's own board, else the
// board of the same number of views.
std::string board_for(const DatasetManifest& m) {
  if (!m.preset.empty() && fs::exists(leaderboard_path(m.preset))) return m.preset;
  return m.num_views >= 5 ? "csrd5" : "csrd2";
}

std::string bench_command_line(const BenchRequest& r) {
  std::ostringstream c;
  c << "csrd bench";
  if (!r.dataset.empty())
    c << " --dataset " << r.dataset.string();
  else
    c << " --preset " << r.preset;
  if (!r.scene_file.empty()) c << " --scene " << r.scene_file;
  if (r.frames) c << " --frames " << *r.frames;
  if (r.seed) c << " --seed " << *r.seed;
  for (const auto& s : r.set) c << " --set " << s;
  if (r.detector != kDefaultDetectorModel) c << " --detector " << r.detector;
  for (const auto& s : r.detector_set) c << " --detector-set " << s;
  return c.str();
}

class StageLog {
 public:
  explicit StageLog(bool quiet) : quiet_(quiet) {}
  void say(const std::string& line) const {
    if (!quiet_) std::fprintf(stderr, "csrd bench: %s\n", line.c_str());
  }

 private:
  bool quiet_;
};

}  // namespace

BenchResult run_bench(const BenchRequest& req) {
  if (req.out.empty()) throw InputError("command line", "--out", "required");
  const StageLog log(req.quiet);
  const fs::path cache = req.cache.empty() ? default_bench_cache() : req.cache;
  BenchResult result;
  {
    // The report tree and the cache never land on what the bench reads.
    std::vector<InputPath> inputs = {{req.dataset, "--dataset", InputKind::kDataset},
                                     {req.scene_file, "--scene", InputKind::kFile}};
    for (const auto& [name, file] : req.user_predictions)
      inputs.push_back({file, "--pred " + name, InputKind::kFile});
    check_outputs_avoid_inputs(
        {{req.out, "--out", false, /*replaces_contents=*/true}, {cache, "--cache"}}, inputs);
  }

  // Everything a request can get wrong is checked before the first expensive stage.
  const std::vector<std::string> method_names_run =
      req.methods.empty() && req.user_predictions.empty() ? default_bench_methods() : req.methods;
  {
    std::set<std::string> seen;
    for (const auto& m : method_names_run) {
      find_method(m, "--methods");  // an InputError listing the methods when unknown
      if (!seen.insert(m).second)
        throw InputError("command line", "--methods", "method '" + m + "' given twice");
    }
    for (const auto& [name, file] : req.user_predictions) {
      if (seen.count(name))
        throw InputError("command line", "--pred",
                         "name '" + name + "' is also a bundled method; choose another");
      if (!fs::exists(file)) throw InputError(file.string(), "", "predictions file not found");
    }
  }
  // --detector real: a pretrained detector run on the images (detectors/real_detector.h);
  // else a simulated model.
  const bool real_detector = is_real_detector_model(req.detector);
  if (real_detector && !req.detector_set.empty())
    throw InputError("command line", "--detector-set", "the real detector has no parameters");
  DetectorParams det_params;
  if (!real_detector) {
    det_params = detector_params_for_model(req.detector, "--detector");
    for (const auto& s : req.detector_set) set_detector_param(det_params, s, "--detector-set");
    validate_detector_params(det_params, "--detector-set");
  }
  RealDetectorOptions real_options;
  real_options.cache_dir = cache;
  // Checked before the long stages: the install, and its version for the cache key.
  const std::string real_version =
      real_detector ? real_detector_version(default_real_detector_dir()) : "";

  // ---- dataset ---------------------------------------------------------------------
  auto t0 = Clock::now();
  StageTiming ds("dataset");
  if (!req.dataset.empty()) {
    result.dataset_dir = req.dataset;
    ds.cached = true;
    ds.detail = "given: " + req.dataset.string();
  } else {
    ConfigRequest cr;
    cr.preset = req.preset;
    cr.scene_file = req.scene_file;
    cr.set = req.set;
    cr.frames = req.frames;
    cr.seed = req.seed;
    const SceneConfig config = resolve_config(cr);
    const std::string id = dataset_id(config, /*images=*/true);
    result.dataset_dir = cache / "datasets" / id;
    if (dataset_complete(result.dataset_dir, id)) {
      ds.cached = true;
      ds.detail = "reused " + result.dataset_dir.string();
      log.say("dataset " + id + ": reusing " + result.dataset_dir.string());
    } else {
      log.say("dataset " + id + ": generating " +
              std::to_string(config.train_frames + config.test_frames) + " frames into " +
              result.dataset_dir.string());
      GenerateOptions go;
      go.out = result.dataset_dir;
      go.images = true;
      go.overwrite = true;
      const GenerateSummary s = generate_dataset(config, go);
      ds.detail = std::to_string(s.frames) + " frames, " + std::to_string(s.images) +
                  " images -> " + result.dataset_dir.string();
    }
  }
  const DatasetManifest manifest = read_dataset_manifest(result.dataset_dir);
  if (!manifest.has_images)
    throw InputError((result.dataset_dir / "dataset.json").string(), "has_images",
                     "the bench needs a dataset with images (the methods' appearance uses them)");
  result.dataset_id = manifest.dataset_id;
  result.build = bench_build_identity();
  result.board = board_for(manifest);
  ds.seconds = seconds_since(t0);
  result.stages.push_back(ds);

  // ---- detections ------------------------------------------------------------------
  t0 = Clock::now();
  StageTiming st("detect");
  const Json det_key_json = {
      {"stage", "detect"},
      {"dataset", manifest.dataset_id},
      // Datasets of one id can hold different frames (a --frame-range or a shard): the
      // frames' bytes are part of the key.
      {"frames", dataset_fingerprint(manifest)},
      {"params", real_detector ? Json{{"real", real_options.detector}, {"version", real_version}}
                               : detector_params_json(det_params)},
      {"seed", manifest.seed},
      {"split", req.split.name()},
      {"build", bench_build_identity()}};
  const std::string det_key = key_of(det_key_json);
  const fs::path det_dir =
      cache / "detections" / manifest.dataset_id / (req.detector + "-" + det_key);
  result.detections = det_dir / "detections.jsonl";
  result.detection_ids = default_detection_ids_path(result.detections);
  if (stage_done(det_dir)) {
    st.cached = true;
    st.detail = "reused " + det_dir.string();
  } else {
    log.say("detections: model " + req.detector + " on split " + req.split.name());
    DetectRequest dr;
    dr.dataset = result.dataset_dir;
    dr.split = req.split;
    dr.model = req.detector;
    dr.set = req.detector_set;
    dr.set_flag = "--detector-set";
    dr.real_detector = real_options.detector;
    dr.real_cache = cache;
    const DetectResult d = detect_dataset(dr);
    fs::create_directories(det_dir);
    write_detections_jsonl(result.detections, d.detections);
    write_detection_ids_jsonl(result.detection_ids, d.ids);
    write_file_atomic(det_dir / "stats.txt", d.summary);
    Json info = det_key_json;
    info["summary"] = d.summary;
    mark_done(det_dir, info);
    st.detail = std::to_string(d.detection_count) + " detections in " + std::to_string(d.images) +
                " images";
  }
  st.seconds = seconds_since(t0);
  result.stages.push_back(st);

  // User submissions are validated against the dataset and detections before any method
  // runs, so a broken file fails in seconds, not after the registration stage.
  EvalData data;
  bool data_loaded = false;
  // The dataset and detections are read once; each submission is swapped in and validated.
  auto load_submission = [&](const fs::path& file) {
    if (data_loaded) return swap_predictions(data, file, req.split);
    data = load_eval_data({result.dataset_dir, result.detections, result.detection_ids, file},
                          req.split);
    data_loaded = true;
  };
  for (const auto& [name, file] : req.user_predictions) load_submission(file);

  // ---- registration ----------------------------------------------------------------
  const std::string mp = model_preset(manifest.preset);
  const fs::path loconet_file = default_loconet_path(mp);
  const fs::path params_file = default_tuned_params_path(mp);
  std::vector<std::string> to_run;
  std::vector<fs::path> to_run_dirs;
  std::vector<Json> to_run_keys;
  for (const auto& name : method_names_run) {
    const Json key_json = {{"stage", "register"},
                           {"dataset", manifest.dataset_id},
                           {"detections", det_key},
                           {"method", name},
                           {"split", req.split.name()},
                           {"loconet", file_sha_or_missing(loconet_file)},
                           {"params", file_sha_or_missing(params_file)},
                           {"reid_network", file_sha_or_missing(default_reid_network_path(mp))},
                           {"build", bench_build_identity()}};
    const fs::path dir =
        cache / "predictions" / manifest.dataset_id / (name + "-" + key_of(key_json));
    MethodOutcome mo;
    mo.name = name;
    mo.predictions = dir / "predictions.json";
    result.methods.push_back(mo);
    if (stage_done(dir)) continue;
    to_run.push_back(name);
    to_run_dirs.push_back(dir);
    to_run_keys.push_back(key_json);
  }
  t0 = Clock::now();
  StageTiming rs("register");
  if (to_run.empty()) {
    rs.cached = !method_names_run.empty();
    rs.detail = rs.cached ? "reused " + std::to_string(method_names_run.size()) + " methods"
                          : "no bundled methods";
  } else {
    std::string names;
    for (const auto& m : to_run) names += (names.empty() ? "" : ", ") + m;
    log.say("register: " + names + " (LocoNet and parameters of preset " + mp + ")");
    RegisterRequest rr;
    rr.dataset = result.dataset_dir;
    rr.detections = result.detections;
    rr.detections_gt = result.detection_ids;
    rr.methods = to_run;
    rr.split = req.split;
    rr.loconet = loconet_file;
    rr.params = params_file;
    const std::vector<Predictions> preds = register_dataset(rr);
    for (size_t i = 0; i < preds.size(); ++i) {
      fs::create_directories(to_run_dirs[i]);
      write_predictions(to_run_dirs[i] / "predictions.json", preds[i]);
      mark_done(to_run_dirs[i], to_run_keys[i]);
    }
    rs.detail = names + " on " + std::to_string(preds.front().frames.size()) + " frames";
    if (to_run.size() < method_names_run.size())
      rs.detail += " (" + std::to_string(method_names_run.size() - to_run.size()) + " reused)";
  }
  rs.seconds = seconds_since(t0);
  result.stages.push_back(rs);
  for (const auto& [name, file] : req.user_predictions) {
    MethodOutcome mo;
    mo.name = name;
    mo.user = true;
    mo.predictions = file;
    result.methods.push_back(mo);
  }

  // ---- evaluation + figures ----------------------------------------------------------
  t0 = Clock::now();
  StageTiming es("eval");
  const std::string command = bench_command_line(req);
  fs::create_directories(req.out / "methods");
  const fs::path figures = req.out / "figures";
  std::string figure_method;
  for (const auto& m : result.methods)
    if (m.name == "bevsee") figure_method = m.name;
  if (figure_method.empty() && !result.methods.empty()) figure_method = result.methods[0].name;
  for (MethodOutcome& m : result.methods) {
    load_submission(m.predictions);
    EvalRequest er;
    er.options.split = req.split;
    er.report.detector = real_detector ? "real " + real_options.detector : req.detector;
    er.report.command = command + (m.user ? " --pred " + m.name + "=" + m.predictions.string()
                                          : " --methods " + m.name);
    er.out = req.out / "methods" / m.name;
    er.curves = true;
    SubmissionReport report = evaluate_submission(data, er);
    m.result = std::move(report.result);
    m.predicted = data.predictions;
    m.metrics = std::move(report.metrics);
    m.metrics_file = er.out / "metrics.json";
    if (m.name == figure_method) {
      int drawn = 0;
      for (const FrameResult& fr : m.result.frames) {
        if (drawn >= req.figure_frames) break;
        if (!fr.predicted) continue;
        write_frame_figures(data, m.result, fr.frame, result.dataset_dir, figures);
        ++drawn;
      }
    }
  }
  es.seconds = seconds_since(t0);
  es.detail = std::to_string(result.methods.size()) + " methods on split " + req.split.name();
  result.stages.push_back(es);

  // ---- leaderboard + report ----------------------------------------------------------
  t0 = Clock::now();
  Leaderboard board = read_leaderboard(leaderboard_path(result.board));
  std::vector<LeaderboardRow> paper;
  for (const auto& row : board.rows)
    if (row.kind == "paper") paper.push_back(row);
  board.rows = paper;
  for (const MethodOutcome& m : result.methods)
    add_measured_row(board, m.metrics, m.name, m.metrics.value("command", command),
                     m.metrics_file.string());
  const LeaderboardView view{};
  result.leaderboard_text = leaderboard_markdown(board, view);
  result.leaderboard_console = leaderboard_console(board);
  result.leaderboard_markdown = req.out / "leaderboard.md";
  result.leaderboard_csv = req.out / "leaderboard.csv";
  write_file_atomic(result.leaderboard_markdown, result.leaderboard_text);
  write_file_atomic(result.leaderboard_csv, leaderboard_csv(board, view));
  write_leaderboard(req.out / "leaderboard.json", board);
  result.dataset_statistics = dataset_statistics(result.dataset_dir, req.split);
  result.dataset_statistics_json = req.out / "dataset_statistics.json";
  write_json_atomic(result.dataset_statistics_json, to_json(result.dataset_statistics));
  StageTiming rep("report");
  rep.seconds = seconds_since(t0);
  result.stages.push_back(rep);

  result.bench_json = req.out / "bench.json";
  result.report_html = req.out / "report.html";
  Json bj;
  bj["format"] = "csrd-bench 1";
  bj["command"] = command;
  bj["csrd_version"] = CSRD_VERSION;
  bj["build"] = bench_build_identity();
  bj["dataset_id"] = result.dataset_id;
  bj["dataset_dir"] = result.dataset_dir.string();
  bj["detections"] = result.detections.string();
  bj["split"] = req.split.name();
  bj["board"] = result.board;
  bj["dataset_statistics"] = fs::relative(result.dataset_statistics_json, req.out).string();
  bj["models"] = {
      {"preset", mp}, {"loconet", loconet_file.string()}, {"params", params_file.string()}};
  Json stages = Json::array();
  for (const auto& s : result.stages)
    stages.push_back(
        {{"stage", s.stage}, {"seconds", s.seconds}, {"cached", s.cached}, {"detail", s.detail}});
  bj["stages"] = stages;
  Json methods = Json::array();
  for (const auto& m : result.methods)
    methods.push_back({{"method", m.name},
                       {"user", m.user},
                       {"predictions", m.predictions.string()},
                       {"metrics", fs::relative(m.metrics_file, req.out).string()}});
  bj["methods"] = methods;
  write_json_atomic(result.bench_json, bj);
  write_bench_report_html(result, board, data, command, figures, result.report_html);
  return result;
}

std::string stage_table(const std::vector<StageTiming>& stages) {
  std::vector<std::vector<std::string>> rows;
  double total = 0;
  for (const auto& s : stages) {
    // A terminal line: long details (method lists, paths) are cut; bench.json has them whole.
    const std::string detail = s.detail.size() <= 80 ? s.detail : s.detail.substr(0, 77) + "...";
    rows.push_back({s.stage, format_value(s.seconds, 1), s.cached ? "cached" : "run", detail});
    total += s.seconds;
  }
  rows.push_back({"total", format_value(total, 1), "", ""});
  return format_text_table({"stage", "seconds", "", "detail"}, rows);
}

}  // namespace csrd
