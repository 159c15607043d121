#include "core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <mutex>
#include <regex>
#include <vector>

#include "core/error.h"

namespace csrd {

namespace fs = std::filesystem;

namespace {

std::mutex hook_mutex;
WriteFaultHook fault_hook;

WriteFault next_fault(const fs::path& path) {
  std::lock_guard<std::mutex> lock(hook_mutex);
  return fault_hook ? fault_hook(path) : WriteFault::kNone;
}

[[noreturn]] void fail(const fs::path& path, const std::string& what, int err) {
  throw InputError(path.string(), "", what + ": " + std::strerror(err));
}

}  // namespace

void set_write_fault_hook(WriteFaultHook hook) {
  std::lock_guard<std::mutex> lock(hook_mutex);
  fault_hook = std::move(hook);
}

fs::path atomic_temp_path(const fs::path& path) {
  static std::atomic<uint64_t> counter{0};
  return path.parent_path() /
         ("." + path.filename().string() + ".tmp" + std::to_string(::getpid()) + "_" +
          std::to_string(counter++) + path.extension().string());
}

bool is_atomic_temp_path(const fs::path& path) {
  static const std::regex pattern(R"(\..+\.tmp[0-9]+_[0-9]+(\.[^.]*)?)");
  return std::regex_match(path.filename().string(), pattern);
}

int remove_atomic_temp_files(const fs::path& root) {
  std::vector<fs::path> temps;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(root, ec); !ec && it != fs::end(it);
       it.increment(ec))
    if (it->is_regular_file() && is_atomic_temp_path(it->path())) temps.push_back(it->path());
  for (const auto& t : temps) fs::remove(t, ec);
  return static_cast<int>(temps.size());
}

void write_file_atomic(const fs::path& path, const std::string& bytes) {
  const WriteFault fault = next_fault(path);
  const fs::path tmp = atomic_temp_path(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) fail(path, "cannot create the file", errno);
  auto give_up = [&](const std::string& what, int err) {
    ::close(fd);
    ::unlink(tmp.c_str());
    fail(path, what, err);
  };
  const size_t limit = fault == WriteFault::kNone || fault == WriteFault::kCrashAfterRename
                           ? bytes.size()
                           : bytes.size() / 2;
  size_t done = 0;
  while (done < limit) {
    const ssize_t n = ::write(fd, bytes.data() + done, limit - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) give_up("write failed", errno);
    done += static_cast<size_t>(n);
  }
  if (fault == WriteFault::kNoSpace) give_up("write failed", ENOSPC);
  if (fault == WriteFault::kCrashBeforeRename) {
    ::close(fd);
    throw SimulatedCrash(path.string());
  }
  // close() reports deferred write errors on some file systems (NFS, quotas).
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail(path, "write failed", err);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail(path, "cannot move the finished file into place", err);
  }
  if (fault == WriteFault::kCrashAfterRename) throw SimulatedCrash(path.string());
}

}  // namespace csrd
