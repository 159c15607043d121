#include "detectors/real_detector.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <thread>

#include "core/atomic_file.h"
#include "core/cache_dir.h"
#include "core/dataset_files.h"
#include "core/error.h"
#include "core/json_io.h"
#include "core/sha256.h"
#include "generator/scene_config.h"

extern char** environ;

namespace csrd {

namespace fs = std::filesystem;

namespace {

constexpr const char* kSetup = "scripts/setup_real_detector.sh";
constexpr const char* kStamp = "csrd_real_detector.json";

fs::path worker_script() { return data_dir() / "detectors" / "node" / "worker.mjs"; }

std::string tail_of(const fs::path& path, size_t bytes) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return "";
  const std::string all = read_file_bytes(path);
  return all.size() > bytes ? "..." + all.substr(all.size() - bytes) : all;
}

// One worker process: stdin from its job file, stdout to a pipe, stderr to a log.
struct Worker {
  pid_t pid = -1;
  int out_fd = -1;
  fs::path log;
};

Worker spawn_worker(const fs::path& install, const std::string& detector, const fs::path& jobs,
                    const fs::path& log) {
  int fds[2];
  if (pipe(fds) != 0) throw InputError(log.string(), "pipe", std::strerror(errno));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, jobs.c_str(), O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
  posix_spawn_file_actions_addopen(&actions, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  posix_spawn_file_actions_addclose(&actions, fds[1]);
  const std::string script = worker_script().string(), dir = install.string();
  std::vector<std::string> argv_s = {"node", script, "--install", dir, "--detector", detector};
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  Worker w;
  w.log = log;
  const int rc = posix_spawnp(&w.pid, "node", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    throw InputError(
        "node", "PATH",
        std::string("cannot start Node.js (") + std::strerror(rc) + "): run " + kSetup);
  }
  w.out_fd = fds[0];
  return w;
}

}  // namespace

const std::vector<std::pair<std::string, std::string>>& real_detectors() {
  static const std::vector<std::pair<std::string, std::string>> list = {
      {"topdown", "CenterNet person boxes (MobileNetV3, COCO), then MoveNet Thunder on each box"},
      {"multipose", "MoveNet MultiPose Lightning on the whole image (at most 6 people)"},
  };
  return list;
}

fs::path default_real_detector_dir() {
  if (const char* d = std::getenv("CSRD_REAL_DETECTOR_DIR"); d && *d) return d;
  return default_cache_dir() / "real_detector";
}

std::string real_detector_version(const fs::path& install_dir) {
  const fs::path stamp = install_dir / kStamp;
  std::error_code ec;
  if (!fs::is_regular_file(stamp, ec))
    throw InputError(install_dir.string(), kStamp,
                     std::string("the real detector is not installed here: run ") + kSetup +
                         " (Node.js from apt, npm packages from its lock file; or set "
                         "CSRD_REAL_DETECTOR_DIR)");
  const fs::path script = worker_script();
  if (!fs::is_regular_file(script, ec))
    throw InputError(script.string(), "", "the worker script is missing from the data dir");
  return sha256_hex(read_file_bytes(stamp) + read_file_bytes(script)).substr(0, 12);
}

std::vector<DetectorImage> dataset_images(const fs::path& dataset_root,
                                          const DatasetManifest& manifest,
                                          const std::vector<int>& frames) {
  if (!manifest.has_images)
    throw InputError((dataset_root / "dataset.json").string(), "has_images",
                     "the dataset was generated without images (--no-images): a real detector "
                     "needs them");
  std::vector<DetectorImage> out;
  for (int frame : frames) {
    if (!manifest.find_frame(frame))
      throw InputError((dataset_root / "dataset.json").string(), "frames",
                       "frame " + std::to_string(frame) + " is not in the dataset");
    for (int view = 1; view <= manifest.num_views; ++view) {
      const std::optional<fs::path> image =
          dataset_image_path(dataset_root, manifest, frame, "view" + std::to_string(view));
      if (!image)
        throw InputError((dataset_root / "dataset.json").string(), "frame " + std::to_string(frame),
                         "no image of view " + std::to_string(view));
      out.push_back({frame, view, *image});
    }
  }
  return out;
}

fs::path run_real_detector(const fs::path& dataset_root, const DatasetManifest& manifest,
                           const std::vector<int>& frames, const RealDetectorOptions& options) {
  bool known = false;
  for (const auto& [name, what] : real_detectors()) known |= name == options.detector;
  if (!known)
    throw InputError("command line", "--real-detector",
                     "unknown detector '" + options.detector + "' (topdown, multipose)");
  const fs::path install =
      options.install_dir.empty() ? default_real_detector_dir() : options.install_dir;
  const std::string version = real_detector_version(install);
  const std::vector<DetectorImage> images = dataset_images(dataset_root, manifest, frames);
  const fs::path cache = options.cache_dir.empty() ? default_cache_dir() : options.cache_dir;
  const fs::path out_dir =
      cache / "real_detections" / manifest.dataset_id / (options.detector + "-" + version);
  fs::create_directories(out_dir);

  Json list = Json::array();
  std::vector<std::pair<fs::path, fs::path>> pending;  // (image, output)
  for (const DetectorImage& im : images) {
    const std::string rel = "view" + std::to_string(im.view) + "/" + frame_stem(im.frame) + ".json";
    list.push_back({{"frame", im.frame}, {"view", im.view}, {"file", rel}});
    if (!fs::exists(out_dir / rel)) pending.push_back({fs::absolute(im.image), out_dir / rel});
  }

  if (!pending.empty()) {
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    const int n = std::max(1, std::min<int>(options.workers > 0 ? options.workers : cores,
                                            static_cast<int>(pending.size())));
    std::vector<Worker> workers;
    for (int w = 0; w < n; ++w) {
      std::string jobs;
      for (size_t k = w; k < pending.size(); k += n)
        jobs += Json({{"image", pending[k].first.string()}, {"out", pending[k].second.string()}})
                    .dump() +
                "\n";
      const fs::path jobs_file = out_dir / ("jobs_" + std::to_string(w) + ".jsonl");
      write_file_atomic(jobs_file, jobs);
      workers.push_back(spawn_worker(install, options.detector, jobs_file,
                                     out_dir / ("worker_" + std::to_string(w) + ".log")));
    }
    std::atomic<int> finished{0}, readers_done{0};
    std::mutex errors_mutex;
    std::vector<std::string> errors;
    std::vector<std::thread> readers;
    for (const Worker& w : workers)
      readers.emplace_back([&, fd = w.out_fd] {
        FILE* in = fdopen(fd, "r");
        char* line = nullptr;
        size_t cap = 0;
        while (getline(&line, &cap, in) > 0) {
          ++finished;
          if (std::strncmp(line, "error ", 6) == 0) {
            std::lock_guard<std::mutex> lock(errors_mutex);
            errors.emplace_back(line + 6);
          }
        }
        std::free(line);
        std::fclose(in);
        ++readers_done;  // the worker closed its stdout: it has exited or is exiting
      });
    const auto start = std::chrono::steady_clock::now();
    // A live line on a terminal; in a log, a line per tenth of the images.
    const bool tty = isatty(2);
    int last_tenth = -1;
    auto report = [&] {
      const int done = finished.load();
      const int tenth = static_cast<int>(10 * done / pending.size());
      if (!tty && tenth == last_tenth) return;
      last_tenth = tenth;
      const double s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::fprintf(stderr, "%s  real detector (%s, %d workers): %d / %zu images, %.0f s",
                   tty ? "\r" : "", options.detector.c_str(), n, done, pending.size(), s);
      if (done > 0 && done < static_cast<int>(pending.size()))
        std::fprintf(stderr, ", about %.0f s left ", s / done * (pending.size() - done));
      std::fprintf(stderr, tty ? "" : "\n");
      std::fflush(stderr);
    };
    while (readers_done.load() < n) {
      if (options.progress) report();
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
    for (auto& t : readers) t.join();
    if (options.progress) {
      report();
      if (tty) std::fprintf(stderr, "\n");
    }
    for (const Worker& w : workers) {
      int status = 0;
      waitpid(w.pid, &status, 0);
      if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
        throw InputError(w.log.string(), "worker",
                         "the real detector's worker failed: " + tail_of(w.log, 600));
    }
    if (!errors.empty())
      throw InputError(
          errors.front().substr(0, errors.front().find(' ')), "real detector",
          std::to_string(errors.size()) + " image(s) failed, first: " + errors.front());
  }
  for (const auto& entry : list) {
    const fs::path out = out_dir / entry["file"].get<std::string>();
    if (!fs::exists(out))
      throw InputError(out.string(), "", "the real detector wrote no output for this image");
  }
  const fs::path predictions = out_dir / "predictions.json";
  Json doc;
  doc["detector"] = options.detector;
  doc["version"] = version;
  doc["images"] = list;
  write_json_atomic(predictions, doc);
  return predictions;
}

}  // namespace csrd
