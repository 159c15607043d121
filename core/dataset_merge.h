// `csrd merge`: shards (folders made by `csrd generate --shard i/N` or any frame ranges
// of one dataset) into one dataset, byte-identical to the unsharded run. Every copied
// file is checked against its shard's SHA-256 before it is written; the output goes
// through DatasetProgress, so an interrupted merge is finished by running it again.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace csrd {

struct MergeSummary {
  std::string dataset_id;
  int frames_copied = 0;
  int frames_skipped = 0;  // already in the output (an earlier merge, or out is a shard)
  int files_copied = 0;
  int total_frames = 0;
  bool complete = false;
};

// Throws InputError when a shard is unfinished or damaged, the shards belong to
// different datasets, disagree on a frame, or (unless allow_partial) leave frames out.
MergeSummary merge_datasets(const std::filesystem::path& out,
                            const std::vector<std::filesystem::path>& shards,
                            bool allow_partial = false,
                            const std::function<void(int, int)>& progress = {});

}  // namespace csrd
