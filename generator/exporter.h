// The exporters: a dataset written in the layouts other tools read (docs/exports.md).
// One registry entry per format — name, what it writes, whether it takes detections,
// and the function that writes it — is all `csrd export` (its --format choices, help
// and dispatch) and the docs' format list read; a new format is its own
// export_<name>.{h,cpp} plus one entry in exporter.cpp. Also the options, the summary and
// the helpers every exporter shares.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/split.h"

namespace csrd {

struct ExportOptions {
  std::filesystem::path out;
  Split split;                                      // only these frames; default every frame
  std::optional<std::filesystem::path> detections;  // formats with uses_detections only
  bool overwrite = false;   // allow a non-empty out folder (files are replaced)
  bool link_images = true;  // hard-link (else copy) the dataset's images
};

struct ExportSummary {
  int frames = 0;
  int images = 0;  // image files linked or copied
  int files = 0;   // annotation files written
  std::vector<std::string> warnings;
  std::string detections_source;  // formats with detections: where they came from
};

using ExportFunction = ExportSummary (*)(const std::filesystem::path& dataset,
                                         const ExportOptions& options);

struct Exporter {
  std::string name;         // the --format value
  std::string description;  // one line: whose layout, what it holds
  bool uses_detections = false;
  ExportFunction run = nullptr;
};

// Every format, in the order help lists them.
const std::vector<Exporter>& exporters();

// The entry of `name`; an InputError naming `field` and the known formats otherwise.
const Exporter& find_exporter(const std::string& name, const std::string& field = "--format");

// Writes `dataset` in `format`: refuses detections a format does not use, then runs it.
ExportSummary export_dataset(const std::string& format, const std::filesystem::path& dataset,
                             const ExportOptions& options);

// --- helpers the exporters share ---

// Refuses an out folder that is, lies inside or holds the dataset or the detections file
// (even with overwrite), and a non-empty one unless overwrite; creates it.
void prepare_export_dir(const std::filesystem::path& dataset, const ExportOptions& options);
// Hard link, falling back to a copy (other file system); replaces an existing file.
void link_or_copy_file(const std::filesystem::path& from, const std::filesystem::path& to,
                       bool link);

}  // namespace csrd
