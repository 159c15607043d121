// csrd export: the dataset in the layouts other tools read (BEVSee/CSRD, COCO keypoints,
// WILDTRACK/MultiviewX); docs/exports.md.
#include <cstdio>
#include <memory>

#include "cli/command_registry.h"
#include "core/error.h"
#include "generator/export_coco.h"
#include "generator/export_csrd.h"
#include "generator/export_wildtrack.h"

namespace csrd::cli {
namespace {

struct ExportArgs {
  std::string dataset;
  std::string format;
  std::string out;
  std::string detections;
  std::string split = "all";
  bool overwrite = false;
  bool copy_images = false;
};

void add_export(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* cmd = app.add_subcommand("export",
                                     "Write a dataset in the layout of the BEVSee code (csrd), "
                                     "COCO keypoints or WILDTRACK/MultiviewX");
  cmd->add_option("--dataset", args->dataset, "Dataset folder (holding dataset.json)")->required();
  cmd->add_option("--format", args->format, "csrd | coco | wildtrack")
      ->required()
      ->check(CLI::IsMember({"csrd", "coco", "wildtrack"}));
  cmd->add_option("--out", args->out, "Output folder (must be empty unless --overwrite)")
      ->required();
  cmd->add_option(
      "--detections", args->detections,
      "csrd: detections file for fv_sk_box (default: the pifpaf model with the dataset seed)");
  cmd->add_option("--split", args->split, "Frames of this split (all, train, test)")
      ->capture_default_str();
  cmd->add_flag("--overwrite", args->overwrite, "Write into a non-empty --out, replacing files");
  cmd->add_flag("--copy-images", args->copy_images, "Copy images instead of hard-linking them");
  cmd->callback([args] {
    ExportOptions options;
    options.out = args->out;
    options.overwrite = args->overwrite;
    options.link_images = !args->copy_images;
    options.split = args->split;
    if (!args->detections.empty()) {
      if (args->format != "csrd")
        throw InputError("command line", "--detections", "only --format csrd uses detections");
      options.detections = args->detections;
    }
    ExportSummary s;
    if (args->format == "csrd") s = export_csrd(args->dataset, options);
    if (args->format == "coco") s = export_coco(args->dataset, options);
    if (args->format == "wildtrack") s = export_wildtrack(args->dataset, options);
    for (const auto& w : s.warnings) std::fprintf(stderr, "csrd export: warning: %s\n", w.c_str());
    std::printf(
        "csrd export: %s, %d frames, %d annotation files, %d images%s -> %s\n",
        args->format.c_str(), s.frames, s.files, s.images,
        s.detections_source.empty() ? "" : (", fv_sk_box from " + s.detections_source).c_str(),
        args->out.c_str());
  });
}

const RegisterCommands registration([](CLI::App& app) { add_export(app); });

}  // namespace
}  // namespace csrd::cli
