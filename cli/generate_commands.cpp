// csrd generate, csrd presets.
#include <tbb/global_control.h>
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>

#include "cli/command_registry.h"
#include "core/json_io.h"
#include "core/output_paths.h"
#include "generator/dataset_writer.h"
#include "generator/scene_config.h"

namespace csrd::cli {
namespace {

void print_progress(int done, int total) {
  const int width = 40;
  const int filled = total ? width * done / total : width;
  std::fprintf(stderr, "\r[%.*s%*s] %d/%d frames", filled,
               "========================================", width - filled, "", done, total);
  if (done == total) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

struct GenerateArgs {
  ConfigRequest request;
  std::string out;
  bool no_images = false;
  bool overwrite = false;
  bool resume = false;
  std::string frame_range;
  std::string shard;
  int frames = 0;
  uint64_t seed = 0;
  int threads = 0;
};

void add_generate(CLI::App& app) {
  auto args = std::make_shared<GenerateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "generate", "Generate a CSRD-style dataset: annotations, and RGB/depth/id images");
  cmd->add_option("--preset", args->request.preset,
                  "Preset name in scenes/ (see `csrd presets`) or a JSON file")
      ->capture_default_str();
  cmd->add_option("--scene", args->request.scene_file,
                  "User scene file overriding the preset (may name its own \"preset\")");
  cmd->add_option("--set", args->request.set,
                  "Override one field, e.g. --set people.walkers_max=12 (repeatable)");
  cmd->add_option("--frames", args->frames,
                  "Generate this many frames in all, keeping the preset's train/test proportions")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seed", args->seed, "Dataset seed (default: the preset's)");
  cmd->add_option("--frame-range", args->frame_range,
                  "Only frames a..b-1 (\"a:b\"); the bytes equal those of a full run");
  cmd->add_option("--shard", args->shard,
                  "Only shard i of N (\"i/N\", 0-based): frames [i*T/N, (i+1)*T/N) of the T "
                  "frames; join the shard folders with `csrd merge`");
  cmd->add_option("--out", args->out, "Output dataset folder")->required();
  cmd->add_flag("--resume", args->resume,
                "Keep the frames already done in --out (after a kill, a full disk, ...) and "
                "make only the rest; the result equals an uninterrupted run byte for byte");
  cmd->add_flag("--no-images", args->no_images,
                "Write annotations only (no RGB, depth or id images)");
  cmd->add_flag("--overwrite", args->overwrite, "Replace another dataset found in --out");
  add_threads_option(*cmd, args->threads);
  cmd->callback([args, cmd] {
    if (cmd->count("--frames")) args->request.frames = args->frames;
    if (cmd->count("--seed")) args->request.seed = args->seed;
    const std::string& preset = args->request.preset;
    check_outputs_avoid_inputs(
        {{args->out, "--out", false, /*replaces_contents=*/true}},
        {{args->request.scene_file, "--scene", InputKind::kFile},
         {std::filesystem::is_regular_file(preset) ? preset : "", "--preset", InputKind::kFile}});
    const SceneConfig config = resolve_config(args->request);
    GenerateOptions options;
    options.out = args->out;
    options.images = !args->no_images;
    options.overwrite = args->overwrite;
    options.resume = args->resume;
    if (!args->frame_range.empty()) options.frame_range = parse_frame_range(args->frame_range);
    if (!args->shard.empty()) options.shard = parse_shard(args->shard);
    std::unique_ptr<tbb::global_control> threads;
    if (args->threads > 0)
      threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                      args->threads);
    const bool tty = ::isatty(STDERR_FILENO);
    const GenerateSummary s =
        generate_dataset(config, options, tty ? print_progress : std::function<void(int, int)>());
    std::printf(
        "csrd generate: %d frames (%s, %d views), %d people, %d view annotations%s in %.1f s -> "
        "%s\n",
        s.frames, s.dataset_id.c_str(), config.views, s.people, s.view_annotations,
        options.images ? (", " + std::to_string(s.images) + " images").c_str() : "", s.seconds,
        options.out.c_str());
    if (s.frames_skipped > 0 || s.removed_temp_files > 0)
      std::printf(
          "csrd generate: resumed: %d frames were already done, %d leftover temporary "
          "files removed\n",
          s.frames_skipped, s.removed_temp_files);
    if (s.complete)
      std::printf("csrd generate: dataset complete (%d of %d frames)\n", s.frames_done,
                  s.total_frames);
    else
      std::printf(
          "csrd generate: dataset incomplete (%d of %d frames; dataset.json says "
          "\"complete\": false): generate the other frames into it or `csrd merge` the shards\n",
          s.frames_done, s.total_frames);
  });
}

void add_presets(CLI::App& app) {
  auto fields = std::make_shared<bool>(false);
  auto show = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "presets", "List the scene presets, show one resolved, or document every config field");
  cmd->add_flag("--fields", *fields,
                "Print every config field (unit, range, default, meaning) as Markdown");
  cmd->add_option("--show", *show, "Print this preset fully resolved (defaults + preset) as JSON");
  cmd->callback([fields, show] {
    if (*fields) {
      std::cout << config_schema_markdown();
      return;
    }
    if (!show->empty()) {
      ConfigRequest r;
      r.preset = *show;
      std::cout << dump_json(resolve_config(r).resolved);
      return;
    }
    for (const auto& name : preset_names()) {
      ConfigRequest r;
      r.preset = name;
      const SceneConfig c = resolve_config(r);
      std::printf("%-12s %s\n", name.c_str(), c.description.c_str());
    }
  });
}

const RegisterCommands registration([](CLI::App& app) {
  add_generate(app);
  add_presets(app);
});

}  // namespace
}  // namespace csrd::cli
