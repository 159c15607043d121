// Stage fingerprints and the inputs diagnosis: which stage's bytes differ from the
// baseline's decides what the regression report says before its table.
#include <gtest/gtest.h>

#include "core/error.h"
#include "core/json_io.h"
#include "suite/fingerprints.h"

namespace csrd {
namespace {

BenchFingerprints recorded() {
  BenchFingerprints f;
  f.dataset = "d0";
  f.detections = "det0";
  f.detection_ids = "ids0";
  f.predictions = {{"bevsee", "p-bevsee"}, {"csrd-ray", "p-ray"}, {"oracle-ids", "p-oracle"}};
  f.machine = "x86-64 avx512";
  f.version = "0.1.0";
  f.build = "build0";
  return f;
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(Fingerprints, DatasetFilesDifferingIsDiagnosedFirst) {
  const BenchFingerprints base = recorded();
  BenchFingerprints now = base;
  now.dataset = "d1";                     // an image rendered to other bytes ...
  now.predictions["bevsee"] = "p-other";  // ... and so the appearance of a method
  now.machine = "x86-64 avx2";
  const InputsDiagnosis d = diagnose_inputs(base, now);
  EXPECT_EQ(d.stage, DifferingStage::kDataset);
  EXPECT_TRUE(d.dataset_differs);
  EXPECT_FALSE(d.detections_differ);
  EXPECT_EQ(d.predictions_differ, std::vector<std::string>{"bevsee"});
  EXPECT_TRUE(d.machine_differs);
  EXPECT_EQ(d.baseline_machine, "x86-64 avx512");
  EXPECT_EQ(d.machine, "x86-64 avx2");
  EXPECT_TRUE(has(d.text, "dataset files differ")) << d.text;
  EXPECT_TRUE(has(d.text, "baseline recorded on x86-64 avx512, this machine x86-64 avx2"))
      << d.text;
  EXPECT_TRUE(has(d.text, "compare different data")) << d.text;
}

TEST(Fingerprints, DetectionsDifferingWithTheSameDataset) {
  BenchFingerprints now = recorded();
  now.detection_ids = "ids1";
  const InputsDiagnosis d = diagnose_inputs(recorded(), now);
  EXPECT_EQ(d.stage, DifferingStage::kDetections);
  EXPECT_TRUE(has(d.text, "dataset identical; detections differ")) << d.text;
  EXPECT_FALSE(has(d.text, "this machine")) << d.text;  // same machine: not worth a word
}

TEST(Fingerprints, PredictionsDifferingNameTheMethods) {
  BenchFingerprints now = recorded();
  now.predictions["bevsee"] = "p-bevsee-2";
  now.predictions["csrd-ray"] = "p-ray-2";
  now.build = "build1";
  InputsDiagnosis d = diagnose_inputs(recorded(), now);
  EXPECT_EQ(d.stage, DifferingStage::kPredictions);
  EXPECT_EQ(d.predictions_differ, (std::vector<std::string>{"bevsee", "csrd-ray"}));
  EXPECT_TRUE(d.build_differs);
  EXPECT_TRUE(has(d.text,
                  "dataset and detections identical; predictions of bevsee, csrd-ray "
                  "differ: the code of these methods changed"))
      << d.text;
  // The same build making other predictions from the same inputs: on another CPU the
  // methods depend on it, on the same one they are not deterministic.
  now.build = recorded().build;
  now.machine = "x86-64 avx2";
  d = diagnose_inputs(recorded(), now);
  EXPECT_TRUE(has(d.text, "computes them differently on this CPU")) << d.text;
  EXPECT_TRUE(has(d.text, "baseline recorded on x86-64 avx512, this machine x86-64 avx2"))
      << d.text;
  now.machine = recorded().machine;
  d = diagnose_inputs(recorded(), now);
  EXPECT_TRUE(has(d.text, "not deterministic")) << d.text;
}

TEST(Fingerprints, IdenticalInputsAndUnknownMethods) {
  BenchFingerprints now = recorded();
  now.predictions["mine"] = "p-mine";  // a submission the baseline never hashed
  const InputsDiagnosis d = diagnose_inputs(recorded(), now);
  EXPECT_EQ(d.stage, DifferingStage::kNone);
  EXPECT_EQ(d.predictions_unknown, std::vector<std::string>{"mine"});
  EXPECT_TRUE(has(d.text, "the evaluation changed")) << d.text;
  EXPECT_TRUE(has(d.text, "no baseline fingerprint for mine")) << d.text;
}

TEST(Fingerprints, BaselineWithoutFingerprints) {
  const InputsDiagnosis d = diagnose_inputs(std::nullopt, recorded());
  EXPECT_EQ(d.stage, DifferingStage::kUnknown);
  EXPECT_TRUE(has(d.text, "the baseline has no fingerprints")) << d.text;
}

TEST(Fingerprints, DatasetFingerprintCoversEveryFileOnce) {
  DatasetManifest m;
  ManifestFrame a, b;
  a.frame = 0;
  a.files_sha256 = {{"frames/000000.json", "aa"}, {"images/view1/000000.png", "bb"}};
  b.frame = 1;
  b.files_sha256 = {{"frames/000001.json", "cc"}, {"depth/view1/000001.exr", "dd"}};
  m.frames = {a, b};
  const std::string f = dataset_fingerprint(m);
  EXPECT_EQ(f.size(), 64u);
  DatasetManifest reordered = m;
  std::swap(reordered.frames[0], reordered.frames[1]);
  EXPECT_EQ(dataset_fingerprint(reordered), f);  // by path, not by listing order
  DatasetManifest one_byte = m;
  one_byte.frames[1].files_sha256["depth/view1/000001.exr"] = "de";
  EXPECT_NE(dataset_fingerprint(one_byte), f);
}

TEST(Fingerprints, JsonRoundTripAndErrors) {
  const BenchFingerprints f = recorded();
  const Json j = fingerprints_json(f);
  const BenchFingerprints back = read_fingerprints(JsonView(j, "baseline.json", "/fingerprints"));
  EXPECT_EQ(back.dataset, f.dataset);
  EXPECT_EQ(back.detections, f.detections);
  EXPECT_EQ(back.detection_ids, f.detection_ids);
  EXPECT_EQ(back.predictions, f.predictions);
  EXPECT_EQ(back.machine, f.machine);
  EXPECT_EQ(back.version, f.version);
  EXPECT_EQ(back.build, f.build);
  Json bad = j;
  bad["detections"].erase("ids");
  try {
    read_fingerprints(JsonView(bad, "baseline.json", "/fingerprints"));
    FAIL() << "fingerprints without the id sidecar's hash accepted";
  } catch (const InputError& e) {
    EXPECT_TRUE(has(e.what(), "baseline.json")) << e.what();
    EXPECT_TRUE(has(e.what(), "/fingerprints/detections")) << e.what();
  }
}

}  // namespace
}  // namespace csrd
