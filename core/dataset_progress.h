// The state of a dataset folder while something writes into it (csrd generate, csrd
// merge). Each finished frame gets a completion record .csrd_progress/<frame:06d>.json
// ({dataset_id, frame, split, files: {path: sha256}}), written atomically after all of
// the frame's files are in place; dataset.json is written only by finish(), after which
// .csrd_progress/ is removed. A kill -9 at any point therefore leaves either the previous
// dataset.json (still true of the files it lists) or none, plus records that say exactly
// which frames are done. One writer per folder, enforced by flock on
// .csrd_progress/lock (released by the kernel when the process dies).
#pragma once

#include <filesystem>
#include <map>
#include <mutex>
#include <string>

#include "core/dataset_manifest.h"

namespace csrd {

constexpr const char* kProgressDir = ".csrd_progress";

class DatasetProgress {
 public:
  // Takes `root` for the dataset described by `header` (every field but frames): root
  // must be missing, empty, or hold (part of) the same dataset; with `overwrite` a
  // dataset of another id is removed first. Removes leftover temporary files and
  // collects the frames already done (listed by dataset.json or a record, with every
  // file present). Throws InputError naming the folder otherwise.
  DatasetProgress(const std::filesystem::path& root, DatasetManifest header, bool overwrite);
  ~DatasetProgress();
  DatasetProgress(const DatasetProgress&) = delete;
  DatasetProgress& operator=(const DatasetProgress&) = delete;

  const std::filesystem::path& root() const { return root_; }
  const DatasetManifest& header() const { return header_; }
  const ManifestFrame* done(int frame) const;  // nullptr if not done
  int removed_temp_files() const { return removed_temp_files_; }

  // Writes the frame's completion record (its files must be in place). Thread-safe.
  void record(const ManifestFrame& frame);

  // Writes dataset.json listing every done frame (complete or not), removes
  // .csrd_progress/ and returns the manifest.
  DatasetManifest finish();

 private:
  std::filesystem::path root_;
  DatasetManifest header_;
  std::map<int, ManifestFrame> done_;
  std::mutex mutex_;
  int lock_fd_ = -1;
  int removed_temp_files_ = 0;
};

// Frames of shard i of n (0 <= i < n): the contiguous block
// [floor(i * total / n), floor((i + 1) * total / n)).
std::pair<int, int> shard_frame_range(int index, int count, int total_frames);
// Parses "i/N" (0-based i < N).
std::pair<int, int> parse_shard(const std::string& text);

}  // namespace csrd
