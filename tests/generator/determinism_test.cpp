// A dataset is a pure function of (config, seed, version): same bytes on re-runs, for a
// frame range generated alone, and for any thread count.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <map>

#include "core/error.h"
#include "core/json_io.h"
#include "core/sha256.h"
#include "generator/dataset_writer.h"
#include "small_dataset.h"

namespace csrd {
namespace {

namespace fs = std::filesystem;
using testing::tree_bytes;

SceneConfig config(const std::vector<std::string>& extra = {}) {
  ConfigRequest r;
  r.preset = "csrd2";
  r.frames = 12;
  r.set = extra;
  return resolve_config(r);
}

fs::path fresh_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("csrd_determinism_" + name);
  fs::remove_all(p);
  return p;
}

GenerateSummary generate(const SceneConfig& c, const fs::path& out, bool images,
                         std::optional<std::pair<int, int>> range = {}) {
  GenerateOptions o;
  o.out = out;
  o.images = images;
  o.frame_range = range;
  return generate_dataset(c, o);
}

TEST(Determinism, SameSeedSameBytesAnyThreadCount) {
  const SceneConfig c = config();
  const fs::path a = fresh_dir("a"), b = fresh_dir("b");
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    generate(c, a, false);
  }
  {
    tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
    generate(c, b, false);
  }
  const auto fa = tree_bytes(a), fb = tree_bytes(b);
  EXPECT_EQ(fa.size(), 13u);  // 12 frames + manifest
  EXPECT_TRUE(fa == fb);
}

TEST(Determinism, FrameRangeAloneEqualsThoseFramesOfTheFullRun) {
  const SceneConfig c = config();
  const fs::path full = fresh_dir("full"), part = fresh_dir("part");
  generate(c, full, false);
  generate(c, part, false, std::make_pair(5, 9));
  const auto ff = tree_bytes(full), fp = tree_bytes(part);
  int frames = 0;
  for (const auto& [name, bytes] : fp) {
    if (name == "dataset.json") continue;
    ASSERT_TRUE(ff.count(name)) << name;
    EXPECT_EQ(bytes, ff.at(name)) << name;
    ++frames;
  }
  EXPECT_EQ(frames, 4);
  // Generating the rest into the same folder completes it: the manifest equals the full run's.
  generate(c, part, false, std::make_pair(0, 5));
  generate(c, part, false, std::make_pair(9, 12));
  EXPECT_EQ(read_file_bytes(part / "dataset.json"), ff.at("dataset.json"));
}

TEST(Determinism, DifferentSeedsDifferAndManifestChecksumsMatchFiles) {
  const fs::path a = fresh_dir("seed1"), b = fresh_dir("seed2");
  generate(config({"seed=1"}), a, false);
  generate(config({"seed=2"}), b, false);
  EXPECT_NE(read_file_bytes(a / "frames/000000.json"), read_file_bytes(b / "frames/000000.json"));
  const DatasetManifest m = read_dataset_manifest(a);
  ASSERT_EQ(m.frames.size(), 12u);
  for (const auto& f : m.frames)
    for (const auto& [path, sha] : f.files_sha256)
      EXPECT_EQ(sha256_file_hex(a / path), sha) << path;
}

TEST(Determinism, RefusesToMixDatasets) {
  const fs::path a = fresh_dir("mix");
  generate(config({"seed=1"}), a, false);
  EXPECT_THROW(generate(config({"seed=2"}), a, false), InputError);
}

}  // namespace
}  // namespace csrd
