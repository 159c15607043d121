// The real detector's adapter: worker orchestration (with a stand-in `node` on PATH that
// speaks the worker protocol, so these tests need no Node.js), caching and resume, error
// reporting, and the import of real MoveNet output (a committed fixture) into detections.
#include "detectors/real_detector.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <set>

#include "core/annotation.h"
#include "core/dataset_files.h"
#include "core/error.h"
#include "core/json_io.h"
#include "generator/dataset_writer.h"
#include "generator/detections_import.h"
#include "generator/scene_config.h"

namespace csrd {
namespace {

namespace fs = std::filesystem;

// Scratch folders of this process, removed when it exits.
fs::path scratch(const std::string& name) {
  static struct Cleanup {
    std::vector<fs::path> paths;
    ~Cleanup() {
      for (const auto& p : paths) fs::remove_all(p);
    }
  } cleanup;
  const fs::path p =
      fs::temp_directory_path() / ("csrd_real_detector_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  cleanup.paths.push_back(p);
  return p;
}

// A tiny dataset with images: 2 frames x 2 views at 96 x 72.
const fs::path& tiny_dataset() {
  static const fs::path path = [] {
    ConfigRequest r;
    r.preset = "csrd2";
    r.frames = 2;
    r.set = {"image.width=96", "image.height=72", "image.samples_per_pixel=1"};
    GenerateOptions options;
    options.out = scratch("dataset");
    generate_dataset(resolve_config(r), options);
    return options.out;
  }();
  return path;
}

// A stand-in for `node worker.mjs`: for each job line writes one fixed prediction to "out"
// (or fails, as FAKE_NODE_MODE says) and logs its start to FAKE_NODE_LOG.
struct FakeNode {
  fs::path dir = scratch("fake_node");
  fs::path log = dir / "starts.log";
  std::string old_path = std::getenv("PATH") ? std::getenv("PATH") : "";
  FakeNode() {
    std::ofstream(dir / "node") << R"sh(#!/bin/bash
echo start >> "$FAKE_NODE_LOG"
[[ "$FAKE_NODE_MODE" == crash ]] && { echo "fake crash: model file unreadable" >&2; exit 3; }
while IFS= read -r line; do
  out="$(sed -E 's/.*"out":"([^"]*)".*/\1/' <<<"$line")"
  if [[ "$FAKE_NODE_MODE" == error ]]; then echo "error $out cannot decode image"; continue; fi
  mkdir -p "$(dirname "$out")"
  echo '[{"keypoints":[10,10,0.9,11,9,0.8,9,9,0.8,12,10,0.5,8,10,0.5,14,20,0.9,6,20,0.9,16,30,0.9,4,30,0.9,17,40,0.9,3,40,0.9,13,45,0.9,7,45,0.9,13,58,0.9,7,58,0.9,13,70,0.9,7,70,0.9],"bbox":[2,5,16,66],"score":0.8}]' > "$out.tmp" && mv "$out.tmp" "$out"
  echo "done $out"
done
)sh";
    fs::permissions(dir / "node", fs::perms::owner_all);
    setenv("PATH", (dir.string() + ":" + old_path).c_str(), 1);
    setenv("FAKE_NODE_LOG", log.c_str(), 1);
    setenv("FAKE_NODE_MODE", "ok", 1);
  }
  ~FakeNode() { setenv("PATH", old_path.c_str(), 1); }
  int starts() const {
    if (!fs::exists(log)) return 0;
    std::ifstream in(log);
    int n = 0;
    for (std::string l; std::getline(in, l);) ++n;
    return n;
  }
};

fs::path installed(const std::string& stamp = R"({"models_package": "test"})") {
  const fs::path dir = scratch("install");
  std::ofstream(dir / "csrd_real_detector.json") << stamp;
  return dir;
}

RealDetectorOptions options_for(const fs::path& install, const fs::path& cache) {
  RealDetectorOptions o;
  o.install_dir = install;
  o.cache_dir = cache;
  o.workers = 2;
  o.progress = false;
  return o;
}

TEST(RealDetector, NotInstalledNamesTheSetupCommand) {
  const fs::path empty = scratch("empty");
  try {
    real_detector_version(empty);
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scripts/setup_real_detector.sh"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find(empty.string()), std::string::npos) << e.what();
  }
}

TEST(RealDetector, VersionFollowsTheInstallStamp) {
  EXPECT_NE(real_detector_version(installed(R"({"a": 1})")),
            real_detector_version(installed(R"({"a": 2})")));
  EXPECT_EQ(real_detector_version(installed(R"({"a": 1})")),
            real_detector_version(installed(R"({"a": 1})")));
}

TEST(RealDetector, RunsWorkersCachesEveryImageAndResumes) {
  FakeNode fake;
  const fs::path& root = tiny_dataset();
  const DatasetManifest manifest = read_dataset_manifest(root);
  const fs::path install = installed(), cache = scratch("cache");
  const fs::path predictions =
      run_real_detector(root, manifest, {0, 1}, options_for(install, cache));
  EXPECT_EQ(fake.starts(), 2);  // one worker per requested core
  const Json doc = read_json_file(predictions);
  ASSERT_EQ(doc["images"].size(), 4u);  // 2 frames x 2 views
  std::set<std::pair<int, int>> seen;
  for (const auto& im : doc["images"]) {
    seen.insert({im["frame"].get<int>(), im["view"].get<int>()});
    EXPECT_TRUE(fs::exists(predictions.parent_path() / im["file"].get<std::string>()));
  }
  EXPECT_EQ(seen.size(), 4u);
  // What `csrd detect --model real` does next: the --from import.
  const auto frames = read_dataset_frames(root, manifest, Split::all());
  const ImportResult r = import_detections(predictions, frames);
  EXPECT_EQ(r.images, 4);
  size_t detections = 0;
  for (const auto& [number, f] : r.detections.frames)
    for (const auto& v : f.views) detections += v.detections.size();
  EXPECT_EQ(detections, 4u);

  // Cached: no worker starts again. One output removed: only it is redone.
  run_real_detector(root, manifest, {0, 1}, options_for(install, cache));
  EXPECT_EQ(fake.starts(), 2);
  fs::remove(predictions.parent_path() / doc["images"][2]["file"].get<std::string>());
  run_real_detector(root, manifest, {0, 1}, options_for(install, cache));
  EXPECT_EQ(fake.starts(), 3);  // one image left: one worker
  // Another installed version is another cache entry.
  const fs::path other =
      run_real_detector(root, manifest, {0, 1}, options_for(installed(R"({"v": 2})"), cache));
  EXPECT_NE(other.parent_path(), predictions.parent_path());
}

TEST(RealDetector, ImageErrorsAndWorkerCrashesAreReported) {
  FakeNode fake;
  const fs::path& root = tiny_dataset();
  const DatasetManifest manifest = read_dataset_manifest(root);
  setenv("FAKE_NODE_MODE", "error", 1);
  try {
    run_real_detector(root, manifest, {0}, options_for(installed(), scratch("cache_err")));
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot decode image"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("2 image(s) failed"), std::string::npos) << e.what();
  }
  setenv("FAKE_NODE_MODE", "crash", 1);
  try {
    run_real_detector(root, manifest, {0}, options_for(installed(), scratch("cache_crash")));
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fake crash: model file unreadable"), std::string::npos)
        << e.what();
  }
}

TEST(RealDetector, NeedsImagesAndKnownDetectors) {
  ConfigRequest r;
  r.preset = "csrd2";
  r.frames = 2;
  GenerateOptions options;
  options.out = scratch("no_images");
  options.images = false;
  generate_dataset(resolve_config(r), options);
  const DatasetManifest manifest = read_dataset_manifest(options.out);
  EXPECT_THROW(dataset_images(options.out, manifest, {0}), InputError);
  RealDetectorOptions bad = options_for(installed(), scratch("cache_bad"));
  bad.detector = "yolo";
  EXPECT_THROW(run_real_detector(tiny_dataset(), read_dataset_manifest(tiny_dataset()), {0}, bad),
               InputError);
}

// Real MoveNet output (CenterNet + MoveNet Thunder, worker.mjs) on the five views of a
// csrd5 frame, committed with that frame's annotation: the import matches it as measured
// when the fixture was made (a change here is a change of the import, not of the detector).
TEST(RealDetector, CommittedMoveNetOutputImportsAsMeasured) {
  const fs::path data = fs::path(CSRD_TEST_DATA_DIR) / "real_detector";
  const std::vector<FrameAnnotation> frames = {read_frame_annotation(data / "frame_000003.json")};
  Json doc;
  doc["images"] = Json::array();
  for (int view = 1; view <= 5; ++view)
    doc["images"].push_back(
        {{"frame", 3}, {"view", view}, {"file", "view" + std::to_string(view) + "_000003.json"}});
  const ImportResult r = import_detections_json(doc, "fixture", data, frames);
  EXPECT_EQ(r.images, 5);
  EXPECT_EQ(r.stats.people, 89);
  EXPECT_EQ(r.stats.detections, 63);
  EXPECT_EQ(r.stats.false_positives, 9);
}

}  // namespace
}  // namespace csrd
