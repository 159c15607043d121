// csrd verify, csrd merge: checking a dataset folder and joining shards.
#include <cstdio>
#include <memory>

#include "cli/command_registry.h"
#include "core/dataset_merge.h"
#include "core/dataset_verify.h"
#include "generator/dataset_writer.h"

namespace csrd::cli {
namespace {

void add_verify(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "verify",
      "Check a dataset: manifest schema, every frame and file present, every SHA-256, frame "
      "files' schema; prints each problem, exit 1 if there is any");
  cmd->add_option("DIR", *dir, "Dataset folder")->required();
  cmd->callback([dir] {
    VerifyReport r = verify_dataset(*dir);
    const bool id_checked = check_dataset_id(*dir, r);
    for (const auto& p : r.problems)
      std::printf("%s/%s: %s: %s\n", dir->c_str(), p.file.c_str(), p.check.c_str(),
                  p.detail.c_str());
    if (!r.ok()) {
      std::printf("csrd verify: %s: %zu problem(s)\n", dir->c_str(), r.problems.size());
      throw CLI::RuntimeError(1);
    }
    std::printf("csrd verify: %s: OK (%s, complete, %d frames, %d files, all checksums match%s)\n",
                dir->c_str(), r.dataset_id.c_str(), r.frames, r.files,
                id_checked ? ", id recomputed from the config"
                           : "; id not recomputed: made by another csrd version");
  });
}

void add_merge(CLI::App& app) {
  auto out = std::make_shared<std::string>();
  auto shards = std::make_shared<std::vector<std::string>>();
  CLI::App* cmd = app.add_subcommand(
      "merge",
      "Join shard folders of one dataset (csrd generate --shard i/N) into OUT, byte-identical "
      "to the unsharded run; every file is checked against its SHA-256; run again to resume");
  cmd->add_option("OUT", *out, "Output dataset folder (new, empty, or one of the shards)")
      ->required();
  cmd->add_option("SHARD", *shards, "Shard folders")->required();
  cmd->callback([out, shards] {
    std::vector<std::filesystem::path> paths(shards->begin(), shards->end());
    const MergeSummary s = merge_datasets(*out, paths);
    std::printf(
        "csrd merge: %s: %d frames copied (%d files, checksums verified), %d already there -> "
        "%s, %s (%d frames)\n",
        s.dataset_id.c_str(), s.frames_copied, s.files_copied, s.frames_skipped, out->c_str(),
        s.complete ? "complete" : "incomplete", s.total_frames);
  });
}

const RegisterCommands registration([](CLI::App& app) {
  add_verify(app);
  add_merge(app);
});

}  // namespace
}  // namespace csrd::cli
