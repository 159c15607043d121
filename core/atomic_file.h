// Files that appear under their final name only when complete: bytes go to a hidden
// temporary name in the same folder, then rename(2). Every write error names the file
// and the errno text (e.g. "No space left on device"), and removes the temporary file.
#pragma once

#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>

namespace csrd {

// Writes `bytes` to `path` atomically. Throws InputError(path, "", "<what>: <strerror>")
// when the write cannot complete; the final name then still holds its previous content
// (or does not exist).
void write_file_atomic(const std::filesystem::path& path, const std::string& bytes);

// "<dir>/.<name>.tmp<pid>_<n><ext>": unique per process and call, keeps the extension.
std::filesystem::path atomic_temp_path(const std::filesystem::path& path);
// True for names made by atomic_temp_path (left behind only by a killed process).
bool is_atomic_temp_path(const std::filesystem::path& path);
// Removes every leftover temporary file under `root` (recursively); returns how many.
int remove_atomic_temp_files(const std::filesystem::path& root);

// Test hook for the failures a real disk or a kill -9 produces. Called once per
// write_file_atomic with the final path; the returned fault is injected:
//  kNoSpace: the write fails with ENOSPC half way (the normal error path runs);
//  kCrashBeforeRename: half the bytes reach the temporary file, then SimulatedCrash is
//    thrown without any cleanup (what kill -9 leaves behind);
//  kCrashAfterRename: the file is complete under its final name, then SimulatedCrash.
enum class WriteFault { kNone, kNoSpace, kCrashBeforeRename, kCrashAfterRename };
using WriteFaultHook = std::function<WriteFault(const std::filesystem::path& path)>;
void set_write_fault_hook(WriteFaultHook hook);  // empty = no faults (the default)

struct SimulatedCrash : std::runtime_error {
  explicit SimulatedCrash(const std::string& path)
      : std::runtime_error("simulated crash while writing " + path) {}
};

}  // namespace csrd
