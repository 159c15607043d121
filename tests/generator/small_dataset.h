// Shared fixtures of the generator tests: one small generated csrd5 dataset
// (annotations only), fresh scratch folders, and a folder's files as bytes.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <map>
#include <string>

#include "core/json_io.h"
#include "generator/dataset_writer.h"

namespace csrd::testing {

// A dataset generated once for every test process of the binary, into
// <tmp>/<prefix><dataset id>: generated into a private folder, then renamed into place.
inline std::filesystem::path generated_once(const SceneConfig& config, GenerateOptions options,
                                            const std::string& prefix) {
  namespace fs = std::filesystem;
  const fs::path final_dir =
      fs::temp_directory_path() / (prefix + dataset_id(config, options.images));
  if (fs::exists(final_dir / "dataset.json")) return final_dir;
  const fs::path tmp = final_dir.string() + ".tmp" + std::to_string(::getpid());
  fs::remove_all(tmp);
  options.out = tmp;
  generate_dataset(config, options);
  std::error_code ec;
  fs::rename(tmp, final_dir, ec);  // another process may have won the race: use its copy
  fs::remove_all(tmp);
  return final_dir;
}

// A 6-frame csrd5 dataset (annotations only).
inline const std::filesystem::path& small_dataset() {
  static const std::filesystem::path path = [] {
    ConfigRequest r;
    r.preset = "csrd5";
    r.frames = 6;
    GenerateOptions options;
    options.images = false;
    return generated_once(resolve_config(r), options, "csrd_export_tests_");
  }();
  return path;
}

// An empty folder private to this process: <tmp>/csrd_<suite>_<name>_<pid>.
inline std::filesystem::path fresh_dir(const std::string& suite, const std::string& name) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() /
                                  ("csrd_" + suite + "_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  return p;
}

// Every regular file under `root`, by path relative to it, with its bytes (none when
// the folder does not exist: a run killed before it made it).
inline std::map<std::string, std::string> tree_bytes(const std::filesystem::path& root) {
  std::map<std::string, std::string> files;
  if (!std::filesystem::exists(root)) return files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(root))
    if (e.is_regular_file())
      files[std::filesystem::relative(e.path(), root).generic_string()] = read_file_bytes(e.path());
  return files;
}

}  // namespace csrd::testing
