// csrd crops: labelled person crops of a dataset's train split, the re-id network's
// training data (scripts/train_reid.py trains on them).
#include <cstdio>
#include <memory>

#include "cli/command_registry.h"
#include "core/output_paths.h"
#include "pipeline/reid_crops.h"

namespace csrd::cli {
namespace {

struct CropsArgs {
  std::string dataset, detections, out, split = "train";
  double min_height_px = 24;
};

void add_crops(CLI::App& app) {
  auto a = std::make_shared<CropsArgs>();
  CLI::App* cmd = app.add_subcommand(
      "crops",
      "Write labelled 128x64 person crops of a dataset's detections (identities from the id "
      "sidecar and the annotations) for training the re-id network");
  cmd->add_option("--dataset", a->dataset, "Dataset folder")->required();
  cmd->add_option("--detections", a->detections,
                  "Detections (sidecar beside; default <dataset>/detections.jsonl)");
  cmd->add_option("--out", a->out, "Output folder (new or empty)")->required();
  cmd->add_option("--split", a->split, "Frames of this split (train, test, all)")
      ->capture_default_str();
  cmd->add_option("--min-height", a->min_height_px, "Smallest box height kept, pixels")
      ->capture_default_str();
  cmd->callback([a] {
    ReidCropRequest r;
    r.dataset = a->dataset;
    r.detections = a->detections.empty() ? r.dataset / "detections.jsonl"
                                         : std::filesystem::path(a->detections);
    r.out = a->out;
    r.split = a->split;
    r.min_height_px = a->min_height_px;
    check_outputs_avoid_inputs({{a->out, "--out"}},
                               {{a->dataset, "--dataset", InputKind::kDataset},
                                {r.detections.string(), "--detections", InputKind::kFile}});
    const ReidCropSummary s = write_reid_crops(r);
    std::printf(
        "csrd crops: %d frames, %d images -> %d crops of %d identities (skipped %d false and "
        "%d under %.0f px) -> %s/crops.json\n",
        s.frames, s.images, s.crops, s.identities, s.skipped_false, s.skipped_small,
        r.min_height_px, a->out.c_str());
  });
}

const RegisterCommands registration([](CLI::App& app) { add_crops(app); });

}  // namespace
}  // namespace csrd::cli
