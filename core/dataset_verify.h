// `csrd verify`: is a dataset folder complete and intact? Checks the manifest schema,
// that every frame 0..total-1 is listed with every file it must have, that each listed
// file exists with the recorded SHA-256, that each frame file parses as a frame
// annotation agreeing with the manifest, and that no stray or temporary files sit in the
// dataset's own folders.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace csrd {

struct VerifyProblem {
  std::string file;  // relative to the dataset root ("" = the folder)
  std::string
      check;  // manifest | completeness | missing file | checksum | frame schema | stray file
  std::string detail;  // what is wrong
};

struct VerifyReport {
  std::string dataset_id;
  int total_frames = 0;
  int frames = 0;  // listed by the manifest
  int files = 0;   // listed and checked
  std::vector<VerifyProblem> problems;
  bool ok() const { return problems.empty(); }
};

// progress(done, total) over the listed frames.
VerifyReport verify_dataset(const std::filesystem::path& root,
                            const std::function<void(int, int)>& progress = {});

}  // namespace csrd
