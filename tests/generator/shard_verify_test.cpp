// Sharding, merging and verification: 3 shards merged are the unsharded run byte for
// byte; merge refuses foreign, unfinished, damaged or incomplete shards; verify names
// each damage.
#include <gtest/gtest.h>

#include <fstream>
#include <map>

#include "core/atomic_file.h"
#include "core/dataset_merge.h"
#include "core/dataset_verify.h"
#include "core/error.h"
#include "core/json_io.h"
#include "core/sha256.h"
#include "generator/dataset_writer.h"
#include "small_dataset.h"

namespace csrd {
namespace {

namespace fs = std::filesystem;
using testing::fresh_dir;

std::map<std::string, std::string> tree_bytes(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file())
      files[fs::relative(e.path(), root).generic_string()] = read_file_bytes(e.path());
  return files;
}

SceneConfig tiny_config(int frames, const std::string& seed = "seed=7") {
  ConfigRequest r;
  r.preset = "csrd2";
  r.frames = frames;
  r.set = {"image.width=32", "image.height=24", seed};
  return resolve_config(r);
}

fs::path generate(const SceneConfig& c, const std::string& name,
                  std::optional<std::pair<int, int>> shard = {}, bool images = true) {
  const fs::path out = fresh_dir("shard", name);
  GenerateOptions o;
  o.out = out;
  o.images = images;
  o.shard = shard;
  generate_dataset(c, o);
  return out;
}

// The unsharded run and its 3 shards (7 frames: 2 + 2 + 3), made once per process.
struct Shards {
  fs::path full;
  std::vector<fs::path> shards;
};
const Shards& shards() {
  static const Shards s = [] {
    const SceneConfig c = tiny_config(7);
    Shards r;
    r.full = generate(c, "full");
    for (int i = 0; i < 3; ++i) r.shards.push_back(generate(c, "s" + std::to_string(i), {{i, 3}}));
    return r;
  }();
  return s;
}

bool has_problem(const VerifyReport& r, const std::string& file, const std::string& check) {
  for (const auto& p : r.problems)
    if (p.file == file && p.check == check) return true;
  return false;
}

std::string problems(const VerifyReport& r) {
  std::string text;
  for (const auto& p : r.problems) text += p.file + ": " + p.check + ": " + p.detail + "\n";
  return text;
}

TEST(Shard, PartitionIsContiguousAndCoversEveryFrameOnce) {
  for (int total : {1, 7, 100, 2000})
    for (int n : {1, 2, 3, 7, 16}) {
      int next = 0;
      for (int i = 0; i < n; ++i) {
        const auto [a, b] = shard_frame_range(i, n, total);
        EXPECT_EQ(a, next);
        EXPECT_LE(b - a, total / n + 1);
        next = b;
      }
      EXPECT_EQ(next, total);
    }
  EXPECT_EQ(parse_shard("2/3"), std::make_pair(2, 3));
  for (const char* bad : {"3/3", "-1/3", "1/0", "1", "a/b", "1/3x"})
    EXPECT_THROW(parse_shard(bad), InputError) << bad;
}

TEST(Shard, ThreeShardsMergedEqualTheUnshardedRunByteForByte) {
  const Shards& s = shards();
  for (const auto& shard : s.shards) {
    const DatasetManifest m = read_dataset_manifest(shard);
    EXPECT_FALSE(m.complete());
    EXPECT_FALSE(verify_dataset(shard).ok());  // a shard alone is incomplete
  }
  const fs::path out = fresh_dir("shard", "merged");
  const MergeSummary sum = merge_datasets(out, s.shards);
  EXPECT_TRUE(sum.complete);
  EXPECT_EQ(sum.frames_copied, 7);
  const auto merged = tree_bytes(out), full = tree_bytes(s.full);
  EXPECT_EQ(merged.size(), full.size());
  EXPECT_TRUE(merged == full);
  EXPECT_TRUE(verify_dataset(out).ok()) << problems(verify_dataset(out));
  // Merging again, or into one of the shards, gives the same bytes.
  EXPECT_EQ(merge_datasets(out, s.shards).frames_skipped, 7);
  EXPECT_TRUE(tree_bytes(out) == full);
  const fs::path in_place = fresh_dir("shard", "in_place");
  fs::copy(s.shards[1], in_place, fs::copy_options::recursive);
  merge_datasets(in_place, {s.shards[0], in_place, s.shards[2]});
  EXPECT_TRUE(tree_bytes(in_place) == full);
}

TEST(Shard, MergeRefusesOtherDatasetsMissingFramesAndDamage) {
  const Shards& s = shards();
  // Missing frames: shard 1 of 3 left out.
  try {
    merge_datasets(fresh_dir("shard", "m1"), {s.shards[0], s.shards[2]});
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("leave out 2 of 7 frames (2..3)"), std::string::npos)
        << e.what();
  }
  // Another dataset (seed).
  const fs::path other = generate(tiny_config(7, "seed=8"), "other", {{1, 3}});
  try {
    merge_datasets(fresh_dir("shard", "m2"), {s.shards[0], other, s.shards[2]});
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("shard of another dataset"), std::string::npos)
        << e.what();
  }
  // A damaged file in a shard.
  const fs::path damaged = fresh_dir("shard", "damaged");
  fs::copy(s.shards[2], damaged, fs::copy_options::recursive);
  {
    std::fstream f(damaged / "ids/top/000005.png", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(40);
    f.put('\x5a');
  }
  try {
    merge_datasets(fresh_dir("shard", "m3"), {s.shards[0], s.shards[1], damaged});
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("000005.png: damaged"), std::string::npos) << e.what();
  }
  // An unfinished shard (its run was killed before dataset.json).
  const fs::path unfinished = fresh_dir("shard", "unfinished");
  {
    int count = 0;
    set_write_fault_hook([&](const fs::path&) {
      return count++ == 4 ? WriteFault::kCrashBeforeRename : WriteFault::kNone;
    });
    GenerateOptions o;
    o.out = unfinished;
    o.shard = {{1, 3}};
    EXPECT_THROW(generate_dataset(tiny_config(7), o), SimulatedCrash);
    set_write_fault_hook({});
  }
  try {
    merge_datasets(fresh_dir("shard", "m4"), {s.shards[0], unfinished, s.shards[2]});
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unfinished shard"), std::string::npos) << e.what();
  }
  const VerifyReport r = verify_dataset(unfinished);
  EXPECT_TRUE(has_problem(r, "dataset.json", "manifest")) << problems(r);
}

TEST(Verify, FindsAFlippedByteAMissingFileAMissingFrameAndStrays) {
  const fs::path dir = fresh_dir("verify", "damage");
  fs::copy(shards().full, dir, fs::copy_options::recursive);
  const VerifyReport clean = verify_dataset(dir);
  EXPECT_TRUE(clean.ok()) << problems(clean);
  EXPECT_EQ(clean.frames, 7);
  EXPECT_EQ(clean.files, 7 * 10);

  {  // flipped byte
    std::fstream f(dir / "images/view2/000003.jpg",
                   std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(100);
    const char c = static_cast<char>(f.peek());
    f.put(static_cast<char>(c ^ 1));
  }
  fs::remove(dir / "depth/top/000001.exr");                          // missing file
  write_file_atomic(dir / "frames/.000004.json.tmp99_1.json", "{");  // leftover temp
  write_file_atomic(dir / "detections.jsonl", "{}\n");               // user's file: fine
  {  // a missing frame: frame 6 dropped from the manifest
    Json m = read_json_file(dir / "dataset.json");
    m["frames"].erase(6);
    m["complete"] = false;
    write_json_atomic(dir / "dataset.json", m);
  }
  {  // a frame file of the wrong schema, with a matching checksum
    const std::string bad = "{\"frame\": 2}\n";
    write_file_atomic(dir / "frames/000002.json", bad);
    Json m = read_json_file(dir / "dataset.json");
    m["frames"][2]["files"]["frames/000002.json"] = sha256_hex(bad);
    write_json_atomic(dir / "dataset.json", m);
  }
  const VerifyReport r = verify_dataset(dir);
  EXPECT_TRUE(has_problem(r, "images/view2/000003.jpg", "checksum")) << problems(r);
  EXPECT_TRUE(has_problem(r, "depth/top/000001.exr", "missing file")) << problems(r);
  EXPECT_TRUE(has_problem(r, "dataset.json", "completeness")) << problems(r);
  EXPECT_TRUE(has_problem(r, "frames/000002.json", "frame schema")) << problems(r);
  EXPECT_TRUE(has_problem(r, "frames/.000004.json.tmp99_1.json", "stray file")) << problems(r);
  EXPECT_TRUE(has_problem(r, "frames/000006.json", "stray file")) << problems(r);
  // 5 above + the 10 files of frame 6, now unlisted.
  EXPECT_EQ(r.problems.size(), 15u) << problems(r);

  // A manifest that claims complete with a frame missing is a schema error.
  Json m = read_json_file(dir / "dataset.json");
  m["complete"] = true;
  write_json_atomic(dir / "dataset.json", m);
  EXPECT_TRUE(has_problem(verify_dataset(dir), "dataset.json", "manifest"));
}

TEST(Verify, AConfigEditedAfterGenerationNoLongerMatchesTheId) {
  const fs::path dir = fresh_dir("verify", "edited_config");
  fs::copy(shards().full, dir, fs::copy_options::recursive);
  VerifyReport clean;
  EXPECT_TRUE(check_dataset_id(dir, clean));
  EXPECT_TRUE(clean.ok()) << problems(clean);

  Json m = read_json_file(dir / "dataset.json");
  m["config"]["people"]["walkers_max"] = m["config"]["people"]["walkers_max"].get<int>() + 1;
  write_json_atomic(dir / "dataset.json", m);
  VerifyReport edited;
  EXPECT_TRUE(check_dataset_id(dir, edited));
  EXPECT_TRUE(has_problem(edited, "dataset.json", "dataset id")) << problems(edited);

  m["config"]["people"]["walkers_max"] = "many";  // not a config at all
  write_json_atomic(dir / "dataset.json", m);
  VerifyReport invalid;
  check_dataset_id(dir, invalid);
  EXPECT_TRUE(has_problem(invalid, "dataset.json", "dataset id")) << problems(invalid);

  m["generator_version"] = "0.0.1";  // another version's hash cannot be recomputed here
  write_json_atomic(dir / "dataset.json", m);
  VerifyReport other;
  EXPECT_FALSE(check_dataset_id(dir, other));
  EXPECT_TRUE(other.ok());
}

}  // namespace
}  // namespace csrd
