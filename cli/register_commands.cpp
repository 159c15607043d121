// csrd register: runs a bundled registration method over a dataset's detections and
// writes the submission (predictions.json, eval/README.md).
#include <iostream>
#include <memory>

#include "cli/command_registry.h"
#include "core/dataset_manifest.h"
#include "core/detections.h"
#include "core/error.h"
#include "core/geometry.h"
#include "core/output_paths.h"
#include "core/predictions.h"
#include "pipeline/methods.h"
#include "pipeline/pipeline.h"

namespace csrd::cli {
namespace {

struct RegisterArgs {
  std::string dataset, detections, method = "bevsee", out, split = "test", loconet, params,
                                   detections_gt;
  bool no_images = false, list = false;
};

void add_register(CLI::App& app) {
  auto a = std::make_shared<RegisterArgs>();
  CLI::App* cmd = app.add_subcommand(
      "register", "Run a bundled registration method (pipeline/README.md) and write predictions");
  cmd->add_option("--dataset", a->dataset, "Dataset folder (dataset.json, images/)");
  cmd->add_option("--detections", a->detections, "Detections (detections.jsonl or a folder)");
  cmd->add_option("--method", a->method, "Method name (--list-methods)")->capture_default_str();
  cmd->add_option("--out", a->out, "Submission file to write (predictions.json)");
  cmd->add_option("--split", a->split, "Frames of this split (train, test, all)")
      ->capture_default_str();
  cmd->add_option("--loconet", a->loconet,
                  "LocoNet weights (default assets/models/loconet_<preset>.bin)");
  cmd->add_option("--params", a->params,
                  "Tuned thresholds (default assets/models/registration_<preset>.json)");
  cmd->add_option("--detections-gt", a->detections_gt,
                  "oracle-ids only: the id sidecar (default beside the detections)");
  cmd->add_flag("--no-images", a->no_images, "Ignore the images (no appearance)");
  cmd->add_flag("--list-methods", a->list, "Print the methods and exit");
  cmd->callback([a] {
    if (a->list) {
      // The shipped parameters hold every model a method needs; only the text is printed.
      const TunedParams t = read_tuned_params(default_tuned_params_path("csrd2"));
      for (const auto& n : method_names())
        std::cout << n << "\t" << method_spec(n, t).description << "\n";
      return;
    }
    for (const auto& [flag, value] : {std::pair<std::string, std::string>{"--dataset", a->dataset},
                                      {"--detections", a->detections},
                                      {"--out", a->out}})
      if (value.empty()) throw InputError("command line", flag, "required");
    const bool detections_folder = std::filesystem::is_directory(a->detections);
    check_outputs_avoid_inputs(
        {{a->out, "--out", /*beside_dataset=*/true}},
        {{a->dataset, "--dataset", InputKind::kDataset},
         {a->detections, "--detections", detections_folder ? InputKind::kFolder : InputKind::kFile},
         {detections_folder ? std::filesystem::path() : default_detection_ids_path(a->detections),
          "--detections (its id sidecar)", InputKind::kFile},
         {a->detections_gt, "--detections-gt", InputKind::kFile},
         {a->loconet, "--loconet", InputKind::kFile},
         {a->params, "--params", InputKind::kFile}});
    RegisterRequest r;
    r.dataset = a->dataset;
    r.detections = a->detections;
    r.detections_gt = a->detections_gt;
    r.methods = {a->method};
    r.split = a->split;
    r.loconet = a->loconet;
    r.params = a->params;
    r.use_images = !a->no_images;
    const Predictions pred = std::move(register_dataset(r).front());
    write_predictions(a->out, pred);
    std::cerr << "csrd register: " << pred.method << " on " << pred.frames.size() << " frames -> "
              << a->out << "\n";
  });
}

const RegisterCommands kRegister(add_register);

}  // namespace
}  // namespace csrd::cli
