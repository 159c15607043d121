// Atomic, resumable generation: a crash (simulated at every write, or a real SIGKILL)
// or a full disk at any point, then --resume, gives the bytes of an uninterrupted run;
// an unfinished folder never carries a dataset.json that says complete.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <tbb/global_control.h>

#include <fcntl.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <random>
#include <thread>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/json_io.h"
#include "generator/dataset_writer.h"
#include "small_dataset.h"

extern char** environ;

namespace csrd {
namespace {

namespace fs = std::filesystem;
using testing::fresh_dir;
using testing::tree_bytes;

// 3 frames of csrd2 with 32x24 images: 3 cameras x 3 images + frame + record = 11 writes a
// frame, so every kind of file is a crash point.
SceneConfig tiny_config(int frames = 3) {
  ConfigRequest r;
  r.preset = "csrd2";
  r.frames = frames;
  r.set = {"image.width=32", "image.height=24"};
  return resolve_config(r);
}

GenerateOptions options_for(const fs::path& out, bool images, bool resume = false) {
  GenerateOptions o;
  o.out = out;
  o.images = images;
  o.resume = resume;
  return o;
}

// Counts writes and injects `fault` at write number `at` (0-based).
struct FaultAt {
  int at;
  WriteFault fault;
  int count = 0;
  explicit FaultAt(int at_, WriteFault f) : at(at_), fault(f) {
    set_write_fault_hook(
        [this](const fs::path&) { return count++ == at ? fault : WriteFault::kNone; });
  }
  ~FaultAt() { set_write_fault_hook({}); }
};

// What a folder may look like after a crash: either no dataset.json, or one that is
// true of the files (complete only when every frame's files are there).
void expect_never_falsely_complete(const fs::path& dir,
                                   const std::map<std::string, std::string>& ref) {
  if (!fs::exists(dir / "dataset.json")) return;
  const DatasetManifest m = read_dataset_manifest(dir);
  ASSERT_TRUE(m.complete());
  for (const auto& f : m.frames)
    for (const auto& [rel, sha] : f.files_sha256)
      EXPECT_EQ(read_file_bytes(dir / rel), ref.at(rel)) << rel;
}

class CrashAtEveryWrite : public ::testing::TestWithParam<bool> {};

TEST_P(CrashAtEveryWrite, ResumeGivesTheUninterruptedBytes) {
  const bool images = GetParam();
  const SceneConfig c = tiny_config(images ? 2 : 3);
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);  // fixed write order
  const fs::path ref_dir = fresh_dir("resume", images ? "ref_img" : "ref");
  int writes = 0;
  {
    FaultAt counter(-1, WriteFault::kNone);
    generate_dataset(c, options_for(ref_dir, images));
    writes = counter.count;
  }
  const auto ref = tree_bytes(ref_dir);
  EXPECT_EQ(writes, images ? 2 * 11 + 1 : 3 * 2 + 1);
  EXPECT_FALSE(ref.count(".csrd_progress/lock"));
  int points = 0;
  for (int k = 0; k < writes; ++k) {
    for (WriteFault fault : {WriteFault::kCrashBeforeRename, WriteFault::kCrashAfterRename}) {
      SCOPED_TRACE("crash at write " + std::to_string(k) +
                   (fault == WriteFault::kCrashBeforeRename ? " before" : " after") + " rename");
      const fs::path dir = fresh_dir("resume", "crash");
      {
        FaultAt crash(k, fault);
        EXPECT_THROW(generate_dataset(c, options_for(dir, images)), SimulatedCrash);
      }
      expect_never_falsely_complete(dir, ref);
      const GenerateSummary s = generate_dataset(c, options_for(dir, images, /*resume=*/true));
      EXPECT_TRUE(s.complete);
      EXPECT_EQ(s.removed_temp_files, fault == WriteFault::kCrashBeforeRename ? 1 : 0);
      EXPECT_TRUE(tree_bytes(dir) == ref);
      ++points;
    }
  }
  EXPECT_EQ(points, 2 * writes);
  RecordProperty("crash_points", points);
}

INSTANTIATE_TEST_SUITE_P(Resume, CrashAtEveryWrite, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "Images" : "Annotations"; });

// Two threads, crashes at random writes, a second crash during the resume: still the
// uninterrupted bytes.
TEST(Resume, RandomCrashesWithTwoThreadsAndACrashDuringResume) {
  const SceneConfig c = tiny_config(4);
  tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
  const fs::path ref_dir = fresh_dir("resume", "ref2");
  generate_dataset(c, options_for(ref_dir, true));
  const auto ref = tree_bytes(ref_dir);
  const int writes = 4 * 11 + 1;
  for (uint32_t seed : {1u, 2u, 3u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    const fs::path dir = fresh_dir("resume", "random");
    for (int crash = 0; crash < 2; ++crash) {
      FaultAt f(std::uniform_int_distribution<int>(0, writes / 2)(rng),
                rng() % 2 ? WriteFault::kCrashBeforeRename : WriteFault::kCrashAfterRename);
      if (crash == 0) {
        EXPECT_THROW(generate_dataset(c, options_for(dir, true)), SimulatedCrash);
      } else {
        try {  // the resume may have fewer writes left than the crash point
          generate_dataset(c, options_for(dir, true, true));
        } catch (const SimulatedCrash&) {
        }
      }
    }
    expect_never_falsely_complete(dir, ref);
    EXPECT_TRUE(generate_dataset(c, options_for(dir, true, true)).complete);
    EXPECT_TRUE(tree_bytes(dir) == ref);
  }
}

// A full disk: the error names the file and says why, nothing looks complete, no
// temporary file stays, and --resume finishes.
TEST(Resume, DiskFullStopsClearlyAndResumeFinishes) {
  const SceneConfig c = tiny_config(3);
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const fs::path ref_dir = fresh_dir("resume", "ref_enospc");
  generate_dataset(c, options_for(ref_dir, true));
  const auto ref = tree_bytes(ref_dir);
  for (int k : {5, 20, 33}) {
    SCOPED_TRACE("ENOSPC at write " + std::to_string(k));
    const fs::path dir = fresh_dir("resume", "enospc");
    std::string message;
    {
      FaultAt full(k, WriteFault::kNoSpace);
      try {
        generate_dataset(c, options_for(dir, true));
        ADD_FAILURE() << "no error";
      } catch (const InputError& e) {
        message = e.what();
      }
    }
    EXPECT_NE(message.find(dir.string()), std::string::npos) << message;
    EXPECT_NE(message.find("No space left on device"), std::string::npos) << message;
    EXPECT_FALSE(fs::exists(dir / "dataset.json"));
    for (const auto& [rel, bytes] : tree_bytes(dir)) EXPECT_FALSE(is_atomic_temp_path(rel)) << rel;
    const GenerateSummary s = generate_dataset(c, options_for(dir, true, true));
    EXPECT_TRUE(s.complete);
    EXPECT_TRUE(tree_bytes(dir) == ref);
  }
}

TEST(Resume, TempNamesAreRecognised) {
  const fs::path p = "/x/images/view1/000003.jpg";
  EXPECT_TRUE(is_atomic_temp_path(atomic_temp_path(p)));
  EXPECT_EQ(atomic_temp_path(p).extension(), ".jpg");
  EXPECT_FALSE(is_atomic_temp_path(p));
  EXPECT_FALSE(is_atomic_temp_path("/x/.csrd_progress/lock"));
}

TEST(Resume, SecondWriterIsRefused) {
  const fs::path dir = fresh_dir("resume", "lock");
  const SceneConfig c = tiny_config(2);
  DatasetManifest header;
  header.dataset_id = dataset_id(c, false);
  header.total_frames = c.total_frames();
  DatasetProgress first(dir, header, false);
  EXPECT_THROW(DatasetProgress(dir, header, false), InputError);
}

#ifdef CSRD_BINARY
// The real thing: the csrd binary gets SIGKILL after a random delay, several seeds.
TEST(Resume, RealKillNineThenResume) {
  const fs::path ref_dir = fresh_dir("resume", "kill_ref");
  const std::vector<std::string> base = {
      CSRD_BINARY, "generate",       "--preset", "csrd2",           "--frames",  "4",
      "--set",     "image.width=48", "--set",    "image.height=36", "--threads", "2"};
  auto spawn = [&](const fs::path& out, bool resume) {
    std::vector<std::string> a = base;
    a.insert(a.end(), {"--out", out.string()});
    if (resume) a.push_back("--resume");
    std::vector<char*> argv;
    for (auto& s : a) argv.push_back(s.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    pid_t pid = 0;
    EXPECT_EQ(posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&fa);
    return pid;
  };
  auto wait_for = [](pid_t pid) {
    int status = 0;
    waitpid(pid, &status, 0);
    return status;
  };
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(wait_for(spawn(ref_dir, false)), 0);
  const double run_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const auto ref = tree_bytes(ref_dir);
  int killed = 0;
  for (uint32_t seed : {11u, 12u, 13u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    const fs::path dir = fresh_dir("resume", "kill");
    const pid_t pid = spawn(dir, false);
    // A random point of the run, but no later than its first frame record: on a loaded
    // machine one run can take much less than the reference did, and must still be killed
    // before it finishes.
    const auto kill_at =
        std::chrono::steady_clock::now() +
        std::chrono::duration<double, std::milli>(
            std::uniform_real_distribution<double>(0.4 * run_ms, 0.95 * run_ms)(rng));
    auto has_record = [&] {
      std::error_code ec;
      for (const auto& e : fs::directory_iterator(dir / ".csrd_progress", ec))
        if (e.path().filename().string().rfind("0", 0) == 0) return true;
      return false;
    };
    while (std::chrono::steady_clock::now() < kill_at && !has_record())
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    ::kill(pid, SIGKILL);
    const int status = wait_for(pid);
    if (WIFSIGNALED(status)) ++killed;
    int records = 0, temps = 0;
    for (const auto& [rel, bytes] : tree_bytes(dir)) {
      records += rel.rfind(".csrd_progress/0", 0) == 0;
      temps += is_atomic_temp_path(rel);
    }
    std::printf("kill -9 seed %u: %s, %d frame records, %d temporary files, dataset.json %s\n",
                seed, WIFSIGNALED(status) ? "killed mid-run" : "finished first", records, temps,
                fs::exists(dir / "dataset.json") ? "present" : "absent");
    expect_never_falsely_complete(dir, ref);
    ASSERT_EQ(wait_for(spawn(dir, true)), 0);
    EXPECT_TRUE(tree_bytes(dir) == ref);
  }
  RecordProperty("killed_mid_run", killed);
  EXPECT_GE(killed, 2);  // the delays fall inside the run (one that does not still checks)
}
#endif

}  // namespace
}  // namespace csrd
