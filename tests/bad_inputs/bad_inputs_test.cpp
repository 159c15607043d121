// The bad-input corpus: every file under tests/bad_inputs/<kind>/ is fed to the parser
// of its kind (expected.json says which, and what the error must say). A case passes
// when the parser throws InputError naming the file, the JSON path of the field and
// the expectation; any other exception, a crash or a silent accept fails it.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <set>

#include "assets/human_model.h"
#include "core/annotation.h"
#include "core/dataset_manifest.h"
#include "core/detections.h"
#include "core/error.h"
#include "core/json_io.h"
#include "core/predictions.h"
#include "eval/leaderboard.h"
#include "generator/detections_import.h"
#include "generator/detector_model.h"
#include "generator/scene_config.h"
#include "pipeline/loconet.h"
#include "pipeline/pipeline.h"
#include "suite/regression.h"

namespace csrd {
namespace {

namespace fs = std::filesystem;

const fs::path kCorpus = CSRD_BAD_INPUTS_DIR;

const Json& expected_table() {
  static const Json table = read_json_file(kCorpus / "expected.json");
  return table;
}

std::vector<std::string> case_names() {
  std::vector<std::string> names;
  for (const auto& [name, entry] : expected_table().items()) names.push_back(name);
  return names;
}

std::string substitute(std::string s, const fs::path& path, const fs::path& tmp) {
  auto replace = [&](const std::string& key, const std::string& value) {
    for (size_t at; (at = s.find(key)) != std::string::npos;) s.replace(at, key.size(), value);
  };
  replace("{case}", path.string());
  replace("{dir}", path.parent_path().string());
  replace("{tmp}", tmp.string());
  return s;
}

fs::path scratch_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("csrd_bad_inputs_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// The dataset the "against the dataset" kinds check against: frames 0 and 1, views 1
// and 2, the detections of valid/detections.jsonl.
struct TinyDataset {
  DatasetManifest manifest;
  std::map<int, std::vector<int>> views_by_frame;
  DetectionSet detections;
  std::vector<FrameAnnotation> annotations;
  TinyDataset() {
    manifest.dataset_id = "tiny-000000000000";
    manifest.num_views = 2;
    for (int f : {0, 1}) {
      manifest.frames.push_back({f, "test", {}});
      views_by_frame[f] = {1, 2};
    }
    detections = read_detections(kCorpus / "valid" / "detections.jsonl");
    annotations = {read_frame_annotation(kCorpus / "valid" / "frame_annotation.json")};
  }
};

const TinyDataset& tiny() {
  static const TinyDataset d;
  return d;
}

// Runs the parser of `kind` on `path`; returns normally only if the input was accepted.
void run_parser(const std::string& kind, const fs::path& path) {
  if (kind == "scene_config" || kind == "scene_config_frames") {
    ConfigRequest r;
    r.preset = "";
    r.scene_file = path.string();
    if (kind == "scene_config_frames") r.frames = 10;
    resolve_config(r);
  } else if (kind == "scene_set") {
    ConfigRequest r;
    std::ifstream in(path);
    for (std::string line; std::getline(in, line);)
      if (!line.empty()) r.set.push_back(line);
    resolve_config(r);
  } else if (kind == "detections") {
    read_detections(path);
  } else if (kind == "detection_ids") {
    read_detection_ids(path);
  } else if (kind == "ids_cover") {
    check_detection_ids_cover(tiny().detections, read_detection_ids(path), path.string());
  } else if (kind == "predictions") {
    read_predictions(path);
  } else if (kind == "predictions_validate") {
    validate_predictions(read_predictions(path), tiny().manifest, tiny().views_by_frame,
                         tiny().detections, path.string());
  } else if (kind == "frame_annotation") {
    read_frame_annotation(path);
  } else if (kind == "manifest") {
    dataset_manifest_from_json(read_json_file(path), path.string());
  } else if (kind == "leaderboard") {
    read_leaderboard(path);
  } else if (kind == "detections_import") {
    import_detections(path, tiny().annotations);
  } else if (kind == "registration_params") {
    read_tuned_params(path);
  } else if (kind == "baseline") {
    read_baseline(path);
  } else if (kind == "detector_calibration") {
    detector_params_for_model(path.string(), "--model");
  } else if (kind == "loconet") {
    LocoNet::load(path);
  } else if (kind == "gltf") {
    HumanModel::load_gltf(path);
  } else if (kind == "image") {
    // The views' images of a 64x48 dataset, as `csrd register` reads them.
    FrameInputs in;
    in.frame = 0;
    in.detections = tiny().detections.find_frame(0);
    in.images = {path, path};
    in.width = 64;
    in.height = 48;
    const LocoNet loconet(MlpConfig{kLocoNetInputs, 8, kLocoNetOutputs, 1, 0.0}, 1);
    extract_features(in, loconet);
  } else {
    FAIL() << "unknown parser kind '" << kind << "' in expected.json";
  }
}

class BadInput : public ::testing::TestWithParam<std::string> {};

TEST_P(BadInput, FailsWithAMessageNamingFileFieldAndExpectation) {
  const std::string name = GetParam();
  const Json& e = expected_table().at(name);
  const fs::path path = kCorpus / name;
  ASSERT_TRUE(fs::exists(path)) << path;
  const fs::path tmp = scratch_dir("parser");
  try {
    run_parser(e.at("parser").get<std::string>(), path);
    ADD_FAILURE() << name << ": accepted, expected an InputError";
  } catch (const InputError& err) {
    const std::string what = err.what();
    const std::string file = substitute(e.value("file", std::string("{case}")), path, tmp);
    EXPECT_EQ(err.file(), file) << what;
    EXPECT_NE(what.find(file), std::string::npos) << what;
    if (e.contains("field")) {
      EXPECT_EQ(err.field(), e.at("field").get<std::string>()) << what;
    }
    for (const auto& fragment : e.at("expect"))
      EXPECT_NE(what.find(fragment.get<std::string>()), std::string::npos)
          << name << ": message lacks '" << fragment.get<std::string>() << "': " << what;
  } catch (const std::exception& err) {
    ADD_FAILURE() << name << ": threw a non-InputError: " << err.what();
  }
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadInput, ::testing::ValuesIn(case_names()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string n = info.param;
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

TEST(BadInputCorpus, EveryFileHasAnExpectation) {
  std::set<std::string> listed;
  for (const auto& name : case_names()) listed.insert(name);
  for (const auto& entry : fs::recursive_directory_iterator(kCorpus)) {
    if (!entry.is_regular_file()) continue;
    const std::string rel = fs::relative(entry.path(), kCorpus).generic_string();
    if (rel == "expected.json" || rel == "README.md" || rel.rfind("valid/", 0) == 0 ||
        entry.path().extension() == ".cpp" || entry.path().extension() == ".py")
      continue;
    EXPECT_TRUE(listed.count(rel)) << rel << " has no entry in expected.json";
  }
}

// The base files the cases are derived from are valid, so each case fails for the
// reason it names and not because of its base.
TEST(BadInputCorpus, TheValidBaseFilesAreAccepted) {
  EXPECT_NO_THROW(read_detections(kCorpus / "valid" / "detections.jsonl"));
  EXPECT_NO_THROW(read_frame_annotation(kCorpus / "valid" / "frame_annotation.json"));
  EXPECT_NO_THROW(run_parser("image", kCorpus / "valid" / "image_64x48.png"));
  const TunedParams t = read_tuned_params(kCorpus / "valid" / "registration_params.json");
  EXPECT_EQ(t.reid_metric.dims(), 2);
  EXPECT_EQ(t.reid_rigid_match_similarity_weight_m, 8.0);
  const RegressionBaseline b = read_baseline(kCorpus / "valid" / "baseline.json");
  EXPECT_EQ(b.methods, std::vector<std::string>{"bevsee"});
  EXPECT_EQ(b.tolerance_rule->resamples, 200);
  EXPECT_EQ(LocoNet::load(kCorpus / "valid" / "loconet.bin").frame(), LocoNetFrame::kRay);
  EXPECT_EQ(
      detector_params_for_model((kCorpus / "valid" / "detector_calibration.json").string(), "test")
          .recall_model,
      1);
}

// Huge inputs, made sparse at test time (no disk use): refused by size before reading.
TEST(BadInputCorpus, HugeFilesAreRefusedWithoutReadingThemWhole) {
  const fs::path dir = scratch_dir("huge");
  auto sparse = [&](const std::string& name, uintmax_t bytes) {
    const fs::path p = dir / name;
    std::ofstream(p).put('{');
    fs::resize_file(p, bytes);
    return p;
  };
  const uintmax_t two_gib = uintmax_t{2} << 30;
  struct SizeCase {
    std::string kind;
    fs::path path;
    std::string limit;
  };
  const std::vector<SizeCase> cases = {
      {"predictions", sparse("predictions.json", two_gib), "up to 1024 MiB"},
      // Scene configs are a few kB: a 20 MiB one is refused before it is parsed.
      {"scene_config", sparse("scene.json", uintmax_t{20} << 20), "up to 16 MiB"},
      {"frame_annotation", sparse("000000.json", two_gib), "up to 1024 MiB"},
      {"leaderboard", sparse("board.json", two_gib), "up to 1024 MiB"},
      {"gltf", sparse("human.gltf", two_gib), "up to 1024 MiB"},
  };
  for (const auto& [kind, path, limit] : cases) {
    try {
      run_parser(kind, path);
      ADD_FAILURE() << kind << ": accepted a 2 GiB file";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), path.string());
      EXPECT_NE(std::string(e.what()).find(limit), std::string::npos) << e.what();
    }
  }
  // JSON Lines stream, so the limit is per line: 100 MiB without a newline.
  const fs::path jsonl = sparse("detections.jsonl", uintmax_t{100} << 20);
  try {
    read_detections(jsonl);
    ADD_FAILURE() << "accepted a 100 MiB line";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), jsonl.string() + " line 1");
    EXPECT_NE(std::string(e.what()).find("longer than 64 MiB"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

// The same errors through the csrd binary: exit code 2 and the message on stderr.
TEST(BadInputCorpus, TheCliExitsWithCode2AndTheMessage) {
  int checked = 0;
  for (const auto& name : case_names()) {
    const Json& e = expected_table().at(name);
    if (!e.contains("cli")) continue;
    const fs::path tmp = scratch_dir("cli");
    const fs::path path = kCorpus / name;
    std::string cmd = std::string("'") + CSRD_BINARY + "'";
    for (const auto& arg : e.at("cli"))
      cmd += " '" + substitute(arg.get<std::string>(), path, tmp) + "'";
    cmd += " >'" + (tmp / "stdout.txt").string() + "' 2>'" + (tmp / "stderr.txt").string() + "'";
    const int status = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(status)) << cmd;
    EXPECT_EQ(WEXITSTATUS(status), e.at("exit").get<int>()) << cmd;
    const std::string err = read_file_bytes(tmp / "stderr.txt");
    EXPECT_NE(err.find("csrd: error: "), std::string::npos) << err;
    for (const auto& fragment : e.at("expect"))
      EXPECT_NE(err.find(fragment.get<std::string>()), std::string::npos) << name << ": " << err;
    if (e.contains("field")) {
      EXPECT_NE(err.find(e.at("field").get<std::string>()), std::string::npos) << err;
    }
    EXPECT_FALSE(fs::exists(tmp / "out" / "dataset.json")) << "a failed run left a dataset";
    ++checked;
  }
  EXPECT_GE(checked, 3);
}

}  // namespace
}  // namespace csrd
