// A dataset's bytes do not depend on the CPU (docs/determinism.md): the csrd binary
// generates the same frames with every Embree kernel set this CPU can run
// (CSRD_EMBREE_CONFIG=isa=...), and as on the oldest x86-64 CPU (SSE2 kernels, glibc's
// and libjpeg-turbo's CPU-dispatched code masked). Every file of the dataset,
// dataset.json included, must be byte-identical.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "core/json_io.h"
#include "small_dataset.h"

extern char** environ;

namespace csrd {
namespace {

namespace fs = std::filesystem;
using testing::fresh_dir;
using testing::tree_bytes;

#ifdef CSRD_BINARY

// What glibc must not use to emulate a CPU without AVX/AVX2/FMA/AVX-512.
constexpr const char* kOldCpuTunables =
    "GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX,-AVX2,-FMA,-FMA4,-AVX512F,-AVX512DQ,-AVX512VL,-AVX512BW";
// libjpeg-turbo's own switch: its portable C code instead of its SSE2/AVX2 kernels.
constexpr const char* kNoJpegSimd = "JSIMD_FORCENONE=1";

// Runs csrd with `args` and extra environment entries; returns the exit status.
int run_csrd(const std::vector<std::string>& args, const std::vector<std::string>& env_extra) {
  std::vector<std::string> a = {CSRD_BINARY};
  a.insert(a.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e) {
    const std::string entry = *e;
    if (entry.rfind("CSRD_EMBREE_CONFIG=", 0) == 0 || entry.rfind("GLIBC_TUNABLES=", 0) == 0)
      continue;
    env.push_back(entry);
  }
  env.insert(env.end(), env_extra.begin(), env_extra.end());
  std::vector<char*> envp;
  for (auto& s : env) envp.push_back(s.data());
  envp.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return -1;
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// The Embree ISAs (device config names) this CPU runs, lowest first.
std::vector<std::string> runnable_isas() {
  std::vector<std::string> isas = {"sse2"};  // every x86-64 CPU
  __builtin_cpu_init();
  if (__builtin_cpu_supports("sse4.2")) isas.push_back("sse4.2");
  if (__builtin_cpu_supports("avx")) isas.push_back("avx");
  if (__builtin_cpu_supports("avx2")) isas.push_back("avx2");
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
      __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw"))
    isas.push_back("avx512");
  return isas;
}

struct Variant {
  std::string name;
  std::vector<std::string> env;
};

std::vector<Variant> variants() {
  std::vector<Variant> out;
  const std::vector<std::string> isas = runnable_isas();
  for (auto it = isas.rbegin(); it != isas.rend(); ++it)  // the best first: the reference
    out.push_back({"embree " + *it, {"CSRD_EMBREE_CONFIG=isa=" + *it}});
  // The oldest x86-64 CPU: SSE2 kernels in Embree, no FMA/AVX in glibc, no SIMD in JPEG.
  out.push_back({"embree sse2 + glibc without FMA/AVX + JPEG without SIMD",
                 {"CSRD_EMBREE_CONFIG=isa=sse2", kOldCpuTunables, kNoJpegSimd}});
  return out;
}

// Names the files of `got` that differ from `want` (or are missing on either side).
std::vector<std::string> differing_files(const std::map<std::string, std::string>& want,
                                         const std::map<std::string, std::string>& got) {
  std::vector<std::string> out;
  for (const auto& [name, bytes] : want) {
    const auto it = got.find(name);
    if (it == got.end() || it->second != bytes) out.push_back(name);
  }
  for (const auto& [name, _] : got)
    if (!want.count(name)) out.push_back(name + " (extra)");
  return out;
}

void expect_same_trees(const std::string& what, const std::vector<Variant>& vs,
                       const std::vector<fs::path>& dirs) {
  const auto reference = tree_bytes(dirs[0]);
  ASSERT_GT(reference.size(), 3u);
  for (size_t k = 1; k < dirs.size(); ++k) {
    const std::vector<std::string> diff = differing_files(reference, tree_bytes(dirs[k]));
    std::string list;
    for (size_t i = 0; i < diff.size() && i < 20; ++i) list += "\n  " + diff[i];
    EXPECT_TRUE(diff.empty()) << what << ": " << vs[k].name << " differs from " << vs[0].name
                              << " in " << diff.size() << " of " << reference.size()
                              << " files:" << list;
  }
}

// Two views and the top view at the preset's 4 samples per pixel (edges, creases and
// soft shadows take the anti-aliasing path), people at every distance: every kind of
// ray the renderer traces. Half the preset's resolution keeps the test short.
const std::vector<std::string> kGenerate = {
    "generate", "--preset",         "csrd2",     "--frames", "4", "--set", "image.width=512",
    "--set",    "image.height=384", "--threads", "2"};  // clang-format: one line of flags

TEST(CpuIndependence, DatasetBytesEqualUnderEveryIsa) {
  const std::vector<Variant> vs = variants();
  std::vector<fs::path> dirs;
  for (size_t k = 0; k < vs.size(); ++k) {
    const fs::path dir = fresh_dir("cpu", "gen" + std::to_string(k));
    std::vector<std::string> args = kGenerate;
    args.insert(args.end(), {"--out", dir.string()});
    ASSERT_EQ(run_csrd(args, vs[k].env), 0) << vs[k].name;
    dirs.push_back(dir);
  }
  RecordProperty("variants", static_cast<int>(vs.size()));
  expect_same_trees("dataset", vs, dirs);
}

// The chain after the dataset: simulated detections and two registration methods, on the
// same dataset, with and without glibc's FMA/AVX kernels (csrd's binaries do not use
// them: core/portable_math.cpp).
TEST(CpuIndependence, DetectionsAndPredictionsEqualWithoutFma) {
  const fs::path data = fresh_dir("cpu", "chain_data");
  std::vector<std::string> gen = {"generate", "--preset",    "csrd2", "--frames",
                                  "6",        "--no-images", "--out", data.string()};
  ASSERT_EQ(run_csrd(gen, {}), 0);
  const std::vector<Variant> vs = {{"this CPU", {}}, {"libm without FMA/AVX", {kOldCpuTunables}}};
  std::vector<fs::path> dirs;
  for (size_t k = 0; k < vs.size(); ++k) {
    const fs::path dir = fresh_dir("cpu", "chain" + std::to_string(k));
    fs::create_directories(dir);
    const std::string det = (dir / "detections.jsonl").string();
    ASSERT_EQ(run_csrd({"detect", "--dataset", data.string(), "--model", "pifpaf", "--out", det},
                       vs[k].env),
              0)
        << vs[k].name;
    for (const std::string method : {"bevsee", "csrd-ray"})
      ASSERT_EQ(run_csrd({"register", "--dataset", data.string(), "--detections", det, "--split",
                          "all", "--method", method, "--out", (dir / (method + ".json")).string()},
                         vs[k].env),
                0)
          << vs[k].name << " " << method;
    dirs.push_back(dir);
  }
  expect_same_trees("detections and predictions", vs, dirs);
}

#endif

}  // namespace
}  // namespace csrd
