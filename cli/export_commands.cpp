// csrd export: the dataset in the layouts other tools read (BEVSee/CSRD, COCO keypoints,
// WILDTRACK/MultiviewX); docs/exports.md.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli/command_registry.h"
#include "core/error.h"
#include "generator/exporter.h"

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
  CLI::App* cmd = app.add_subcommand(
      "export", "Write a dataset in the layout another tool reads (generator/exporter.h)");
  cmd->add_option("--dataset", args->dataset, "Dataset folder (holding dataset.json)")->required();
  std::vector<std::string> names;
  std::string formats;
  for (const Exporter& e : exporters()) {
    names.push_back(e.name);
    formats += "\n  " + e.name + ": " + e.description;
  }
  cmd->add_option("--format", args->format, "Layout to write:" + formats)
      ->required()
      ->check(CLI::IsMember(names));
  cmd->add_option("--out", args->out, "Output folder (must be empty unless --overwrite)")
      ->required();
  cmd->add_option(
      "--detections", args->detections,
      "Detections file, for formats that carry detections (csrd: fv_sk_box; default: the "
      "pifpaf model with the dataset seed)");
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
    if (!args->detections.empty()) options.detections = args->detections;
    const ExportSummary s = export_dataset(args->format, args->dataset, options);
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
