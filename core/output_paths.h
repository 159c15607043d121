// Where a command writes, checked against what it reads before anything is written, so no
// csrd command damages its own inputs (a detections file written over a frame annotation,
// an export into the dataset it reads, a merge into one of its shards).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace csrd {

enum class InputKind {
  kFile,     // a file the command reads
  kFolder,   // a folder the command reads (a detections folder, a cache it only reads)
  kDataset,  // a dataset folder: dataset.json and its subfolders
};

struct InputPath {
  std::filesystem::path path;
  std::string field;  // the option naming it, e.g. "--dataset"
  InputKind kind = InputKind::kFile;
};

struct OutputPath {
  std::filesystem::path path;
  std::string field;  // the option naming it, e.g. "--out"
  // A file the command documents it adds beside a dataset (csrd detect's default
  // <dataset>/detections_<model>.jsonl): allowed directly in an input dataset's root folder,
  // never as dataset.json, inside the dataset's subfolders, or over another input.
  bool beside_dataset = false;
  // A folder whose contents the command replaces (export --overwrite, merge, generate
  // --overwrite): no input may lie inside it either.
  bool replaces_contents = false;
};

// `p` made absolute with symlinks of its existing prefix followed (the path that will be
// opened) and no trailing separator, so a symlink, a "../" or a "dir/" spelling cannot hide
// an overlap; equal resolved paths name the same file.
std::filesystem::path resolved_path(const std::filesystem::path& p);

// Throws InputError("command line", output field, ...) naming both paths and options when an
// output resolves to an input, lies inside an input folder or dataset (apart from what
// beside_dataset allows), or, with replaces_contents, holds an input. Empty paths are
// skipped. --overwrite never lifts this.
void check_outputs_avoid_inputs(const std::vector<OutputPath>& outputs,
                                const std::vector<InputPath>& inputs);

}  // namespace csrd
