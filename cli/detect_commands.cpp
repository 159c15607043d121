// csrd detect: flags over detect_dataset (suite/detect_dataset.h), which makes the
// detections (no ids) + the id sidecar, from the simulated detector model,
// a real pretrained detector run on the images (--model real), or a real detector's output
// (--from).
#include <cstdio>
#include <iostream>
#include <memory>

#include "cli/command_registry.h"
#include "core/dataset_files.h"
#include "core/dataset_manifest.h"
#include "core/detections.h"
#include "core/error.h"
#include "core/output_paths.h"
#include "generator/detector_model.h"
#include "suite/detect_dataset.h"
#include "suite/detector_calibration.h"

namespace csrd::cli {
namespace {

struct DetectArgs {
  std::string dataset;
  std::string model = kDefaultDetectorModel;
  std::string out;
  std::string from;
  std::string split = "all";
  std::vector<std::string> set;
  uint64_t seed = 0;
  double min_iou = 0.5;
  bool params = false;
  std::string real_detector = "topdown";
  int workers = 0;
  std::string cache;
};

void add_detect(CLI::App& app) {
  auto args = std::make_shared<DetectArgs>();
  CLI::App* cmd = app.add_subcommand(
      "detect",
      "Detections (boxes + 17 keypoints per view, no ids) and the id sidecar of a dataset");
  cmd->add_option("--dataset", args->dataset, "Dataset folder (holding dataset.json)");
  cmd->add_option("--model", args->model, "Detector model: " + detector_models_help())
      ->capture_default_str();
  cmd->add_option("--real-detector", args->real_detector,
                  "--model real: topdown (CenterNet boxes + MoveNet Thunder) or multipose "
                  "(MoveNet MultiPose)")
      ->capture_default_str();
  cmd->add_option("--workers", args->workers, "--model real: worker processes (0 = one per core)")
      ->capture_default_str();
  cmd->add_option("--cache", args->cache,
                  "--model real: where per-image outputs are cached (default $CSRD_CACHE_DIR or "
                  "~/.cache/csrd)");
  cmd->add_option("--from", args->from,
                  "Ingest a real detector's output instead (format: docs/detections.md)");
  cmd->add_option("--out", args->out,
                  "Detections JSON Lines file (default <dataset>/detections_<model>.jsonl); the "
                  "sidecar goes beside it as <name>_gt.jsonl");
  cmd->add_option("--seed", args->seed, "Detector seed (default: the dataset's seed)");
  cmd->add_option("--set", args->set,
                  "Override a model parameter, e.g. --set sigma_height_frac=0.02 (repeatable)");
  cmd->add_option("--split", args->split, "Frames of this split (all, train, test)")
      ->capture_default_str();
  cmd->add_option("--min-iou", args->min_iou,
                  "--from: least box IoU of a detection matched to a subject")
      ->capture_default_str();
  cmd->add_flag("--params", args->params,
                "Print every model parameter with its value per model (Markdown) and exit");
  cmd->callback([args, cmd] {
    if (args->params) {
      std::cout << detector_params_markdown();
      return;
    }
    if (args->dataset.empty()) throw InputError("command line", "--dataset", "required");
    const std::filesystem::path root = args->dataset;
    const DatasetManifest manifest = read_dataset_manifest(root);
    const Split split = args->split;
    const std::filesystem::path out =
        args->out.empty()
            ? root / ("detections_" +
                      (args->from.empty() ? std::filesystem::path(args->model).stem().string()
                                          : std::string("from")) +
                      ".jsonl")
            : std::filesystem::path(args->out);
    const std::filesystem::path ids_path = default_detection_ids_path(out);
    check_outputs_avoid_inputs(
        {{out, "--out", true},
         {ids_path, "--out (its id sidecar)", true},
         {args->cache, "--cache"}},
        {{root, "--dataset", InputKind::kDataset}, {args->from, "--from", InputKind::kFile}});
    const bool real = is_real_detector_model(args->model);
    if (!real &&
        (cmd->count("--real-detector") || cmd->count("--workers") || cmd->count("--cache")))
      throw InputError("command line", "--real-detector", "applies to --model real only");
    if (!args->from.empty() && (cmd->count("--model") || !args->set.empty()))
      throw InputError("command line", "--from",
                       "--from ingests a file; --model and --set do not apply");
    // Everything is read and checked before anything is written.
    DetectRequest req;
    req.dataset = root;
    req.split = split;
    req.model = args->model;
    req.set = args->set;
    if (cmd->count("--seed")) req.seed = args->seed;
    req.from = args->from;
    req.min_iou = args->min_iou;
    req.real_detector = args->real_detector;
    req.real_workers = args->workers;
    req.real_cache = args->cache;
    const DetectResult r = detect_dataset(req);
    if (!out.parent_path().empty()) std::filesystem::create_directories(out.parent_path());
    write_detections_jsonl(out, r.detections);
    write_detection_ids_jsonl(ids_path, r.ids);
    std::printf("csrd detect: %s -> %s (ids: %s)\n%s", r.what.c_str(), out.string().c_str(),
                ids_path.string().c_str(), r.summary.c_str());
  });
}

void add_calibrate_detector(CLI::App& app) {
  struct Args {
    std::vector<std::string> datasets, detections;
    std::string out, split = "all", name = "movenet";
    uint64_t seed = 1;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate-detector",
      "Fit the simulated detector to a real detector's output on a dataset (recall by size, "
      "visibility and crowding; swaps by facing; joint offsets, noise and drops; duplicates "
      "and false positives) and write a calibration file for `csrd detect --model FILE`");
  cmd->add_option("--dataset", a->datasets,
                  "Dataset the detections were made on (repeatable, one per --detections)")
      ->required();
  cmd->add_option("--detections", a->detections,
                  "The real detector's detections on it (csrd detect --model real; id sidecar "
                  "beside)")
      ->required();
  cmd->add_option("--out", a->out, "Calibration file to write (JSON)")->required();
  cmd->add_option("--split", a->split, "Frames of this split (all, train, test)")
      ->capture_default_str();
  cmd->add_option("--name", a->name, "Model name the parameters carry")->capture_default_str();
  cmd->add_option("--seed", a->seed, "Seed of the simulation runs that correct the fit")
      ->capture_default_str();
  cmd->callback([a] {
    if (a->datasets.size() != a->detections.size())
      throw InputError("command line", "--detections", "give one --detections per --dataset");
    std::vector<OutputPath> outputs = {{a->out, "--out"}};
    std::vector<InputPath> inputs;
    for (size_t i = 0; i < a->datasets.size(); ++i) {
      inputs.push_back({a->datasets[i], "--dataset", InputKind::kDataset});
      inputs.push_back({a->detections[i], "--detections", InputKind::kFile});
      inputs.push_back(
          {default_detection_ids_path(a->detections[i]), "--detections (its id sidecar)"});
    }
    check_outputs_avoid_inputs(outputs, inputs);
    std::vector<DetectorFitSet> sets;
    Json fitted_on = Json::array();
    for (size_t i = 0; i < a->datasets.size(); ++i) {
      const DatasetManifest manifest = read_dataset_manifest(a->datasets[i]);
      DetectorFitSet set;
      set.frames = read_dataset_frames(a->datasets[i], manifest, Split(a->split));
      set.detections = read_detections(a->detections[i]);
      const std::filesystem::path ids_path = default_detection_ids_path(a->detections[i]);
      set.ids = read_detection_ids(ids_path);
      check_detection_ids_cover(set.detections, set.ids, ids_path.string());
      fitted_on.push_back(
          {{"dataset_id", manifest.dataset_id},
           {"preset", manifest.preset},
           {"seed", manifest.seed},
           {"split", a->split},
           {"frames", set.frames.size()},
           {"detections", std::filesystem::path(a->detections[i]).filename().string()}});
      sets.push_back(std::move(set));
    }
    DetectorCalibrationOptions options;
    options.model_name = a->name;
    options.seed = a->seed;
    DetectorCalibration c = calibrate_detector(std::move(sets), options);
    c.file["fitted_on"]["sets"] = fitted_on;
    write_json_atomic(a->out, c.file);
    std::printf("csrd calibrate-detector: %d frames, %d images, %d people -> %s\n%s", c.real.frames,
                c.real.images, c.real.people, a->out.c_str(),
                detection_statistics_table({c.real, c.simulated}).c_str());
  });
}

const RegisterCommands registration([](CLI::App& app) {
  add_detect(app);
  add_calibrate_detector(app);
});

}  // namespace
}  // namespace csrd::cli
