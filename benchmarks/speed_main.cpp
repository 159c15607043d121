// csrd_speed: the speed benchmarks of every stage on the same frames (one Google
// Benchmark binary). Its own flags come first; everything else goes to Google Benchmark.
//
//   csrd_speed [--dataset DIR] [--preset csrd5] [--frames 4] [--set image.width=512 ...]
//              [--cache DIR] [--benchmark_filter=render/] [--benchmark_out=speed.json ...]
//   csrd_speed --markdown speed.json   (prints the tables of a finished run and exits)
//   csrd_speed --paste-into README.md  (re-pastes the document's speed tables; --check
//                                        instead fails when they are stale)
//
// Without --dataset (or $CSRD_SPEED_DATASET) it generates the preset's first frames with
// images into the cache folder ($CSRD_SPEED_CACHE, default <tmp>/csrd-speed-cache) once
// and reuses them while the dataset id matches. scripts/speed.sh runs it and prints the
// Markdown tables; scripts/update_speed_table.sh commits a run into the README.
#include <benchmark/benchmark.h>

#include <tbb/info.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "benchmarks/speed_data.h"
#include "benchmarks/speed_table.h"
#include "core/atomic_file.h"
#include "core/error.h"

namespace {

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      const size_t colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(' ', colon + 1));
    }
  return "unknown";
}

// "--name value" or "--name=value" at argv[i]; advances i past a separate value.
bool take_flag(int argc, char** argv, int& i, const char* name, std::string& value) {
  const size_t n = std::strlen(name);
  if (std::strncmp(argv[i], name, n) != 0) return false;
  if (argv[i][n] == '=') {
    value = argv[i] + n + 1;
    return true;
  }
  if (argv[i][n] != '\0') return false;
  if (i + 1 >= argc)
    throw csrd::InputError("command line", name, "expected a value after " + std::string(name));
  value = argv[++i];
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace csrd;
  try {
    speed::SpeedOptions options;
    if (const char* env = std::getenv("CSRD_SPEED_DATASET"); env && *env) options.dataset = env;
    std::vector<char*> args = {argv[0]};
    bool list_only = false;
    for (int i = 1; i < argc; ++i) {
      std::string v;
      if (take_flag(argc, argv, i, "--dataset", v)) {
        options.dataset = v;
      } else if (take_flag(argc, argv, i, "--preset", v)) {
        options.preset = v;
      } else if (take_flag(argc, argv, i, "--frames", v)) {
        options.frames = std::atoi(v.c_str());
        if (options.frames < 1)
          throw InputError("command line", "--frames", "expected a positive integer, got " + v);
      } else if (take_flag(argc, argv, i, "--set", v)) {
        options.set.push_back(v);
      } else if (take_flag(argc, argv, i, "--cache", v)) {
        options.cache_dir = v;
      } else if (take_flag(argc, argv, i, "--markdown", v)) {
        std::fputs(speed::speed_markdown(read_json_file(v), v).c_str(), stdout);
        return 0;
      } else if (std::string check; take_flag(argc, argv, i, "--paste-into", v) ||
                                    take_flag(argc, argv, i, "--check", check)) {
        const std::string doc = v.empty() ? check : v;
        const std::string text = read_file_bytes(doc);
        const std::filesystem::path folder = std::filesystem::path(doc).parent_path();
        const std::string pasted = speed::paste_speed_tables(
            text, doc, [&](const std::string& path) { return read_json_file(folder / path); });
        if (!check.empty()) {
          if (pasted != text)
            throw InputError(doc, "speed table",
                             "stale: run `csrd_speed --paste-into " + doc + "`");
          std::printf("%s: speed tables are current\n", doc.c_str());
        } else {
          if (pasted != text) write_file_atomic(doc, pasted);
          std::printf("%s %s\n", pasted != text ? "updated" : "unchanged", doc.c_str());
        }
        return 0;
      } else {
        list_only |= std::strncmp(argv[i], "--benchmark_list_tests", 22) == 0;
        args.push_back(argv[i]);
      }
    }
    int n = static_cast<int>(args.size());
    benchmark::Initialize(&n, args.data());
    if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 2;
    if (!list_only) {
      const auto t0 = std::chrono::steady_clock::now();
      const speed::SpeedData& d = speed::speed_data(options);
      const double setup_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      size_t dets = 0, people = 0;
      for (const auto& [frame, fd] : d.detections.frames)
        for (const auto& v : fd.views) dets += v.detections.size();
      for (const auto& a : d.annotations) people += a.subjects.size();
      const auto put = [](const char* key, const std::string& value) {
        benchmark::AddCustomContext(key, value);
      };
      put("cpu_model", cpu_model());
      put("tbb_threads", std::to_string(tbb::info::default_concurrency()));
      put("dataset", d.root.string());
      put("dataset_id", d.manifest.dataset_id);
      put("frames", std::to_string(d.annotations.size()));
      put("views", std::to_string(d.config.views));
      put("image_size", std::to_string(d.config.width) + "x" + std::to_string(d.config.height));
      put("samples_per_pixel", std::to_string(d.config.samples_per_pixel));
      put("people", std::to_string(people));
      put("detections", std::to_string(dets));
      put("pipeline_models", d.model_preset);
      put("setup_seconds", std::to_string(setup_s));
    }
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "csrd_speed: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "csrd_speed: internal error: %s\n", e.what());
    return 1;
  }
}
