#include "suite/fingerprints.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "core/cpu_features.h"
#include "core/error.h"
#include "core/sha256.h"

namespace csrd {
namespace fs = std::filesystem;

namespace {

std::string sha_or_missing(const fs::path& p) {
  return fs::exists(p) ? sha256_file_hex(p) : std::string("missing");
}

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

}  // namespace

std::string dataset_fingerprint(const DatasetManifest& manifest) {
  std::map<std::string, std::string> files;
  for (const ManifestFrame& f : manifest.frames)
    for (const auto& [rel, sha] : f.files_sha256) files[rel] = sha;
  std::string lines;
  for (const auto& [rel, sha] : files) lines += rel + " " + sha + "\n";
  return sha256_hex(lines);
}

BenchFingerprints bench_fingerprints(const BenchResult& result) {
  BenchFingerprints f;
  f.dataset = dataset_fingerprint(read_dataset_manifest(result.dataset_dir));
  f.detections = sha_or_missing(result.detections);
  f.detection_ids = sha_or_missing(result.detection_ids);
  for (const MethodOutcome& m : result.methods)
    f.predictions[m.name] = sha_or_missing(m.predictions);
  f.machine = cpu_features();
  // A forced Embree kernel set (docs/determinism.md) is part of what the machine ran.
  if (const char* embree = std::getenv("CSRD_EMBREE_CONFIG"); embree && *embree)
    f.machine += std::string(", embree ") + embree;
  f.version = CSRD_VERSION;
  f.build = result.build;
  return f;
}

Json fingerprints_json(const BenchFingerprints& f) {
  Json preds = Json::object();
  for (const auto& [method, sha] : f.predictions) preds[method] = sha;
  return {{"dataset", f.dataset},
          {"detections", {{"file", f.detections}, {"ids", f.detection_ids}}},
          {"predictions", preds},
          {"machine", {{"cpu", f.machine}}},
          {"build", {{"version", f.version}, {"id", f.build}}}};
}

BenchFingerprints read_fingerprints(const JsonView& v) {
  v.expect_object();
  for (const auto& [key, _] : v.json().items())
    if (key != "dataset" && key != "detections" && key != "predictions" && key != "machine" &&
        key != "build")
      v.at(key).fail("unknown field (expected dataset, detections, predictions, machine, build)");
  BenchFingerprints f;
  f.dataset = v.at("dataset").as_string();
  const JsonView det = v.at("detections");
  det.expect_object();
  f.detections = det.at("file").as_string();
  f.detection_ids = det.at("ids").as_string();
  const JsonView preds = v.at("predictions");
  preds.expect_object();
  for (const auto& [method, _] : preds.json().items())
    f.predictions[method] = preds.at(method).as_string();
  if (v.has("machine")) {
    v.at("machine").expect_object();
    f.machine = v.at("machine").at("cpu").as_string();
  }
  if (v.has("build")) {
    const JsonView b = v.at("build");
    b.expect_object();
    if (b.has("version")) f.version = b.at("version").as_string();
    if (b.has("id")) f.build = b.at("id").as_string();
  }
  return f;
}

InputsDiagnosis diagnose_inputs(const std::optional<BenchFingerprints>& baseline,
                                const BenchFingerprints& now) {
  InputsDiagnosis d;
  d.machine = now.machine;
  if (!baseline) {
    d.text =
        "inputs unknown: the baseline has no fingerprints, so it cannot tell different data "
        "from changed code (`csrd regress --update` records them; this machine " +
        now.machine + ")";
    return d;
  }
  const BenchFingerprints& b = *baseline;
  d.baseline_machine = b.machine;
  d.machine_differs = b.machine != now.machine;
  d.build_differs = b.build != now.build || b.version != now.version;
  d.dataset_differs = b.dataset != now.dataset;
  d.detections_differ = b.detections != now.detections || b.detection_ids != now.detection_ids;
  for (const auto& [method, sha] : now.predictions) {
    const auto it = b.predictions.find(method);
    if (it == b.predictions.end())
      d.predictions_unknown.push_back(method);
    else if (it->second != sha)
      d.predictions_differ.push_back(method);
  }
  const std::string machines =
      "baseline recorded on " +
      (b.machine.empty() ? std::string("an unrecorded machine") : b.machine) + ", this machine " +
      now.machine;
  const std::string machine_note = d.machine_differs ? " (" + machines + ")" : "";
  if (d.dataset_differs) {
    d.stage = DifferingStage::kDataset;
    d.text = "inputs differ: dataset files differ from the baseline's (" + machines +
             ") — the metrics below compare different data";
  } else if (d.detections_differ) {
    d.stage = DifferingStage::kDetections;
    d.text = "inputs differ: dataset identical; detections differ from the baseline's" +
             machine_note + ": the detector simulation changed — the metrics below compare " +
             "different detections";
  } else if (!d.predictions_differ.empty()) {
    d.stage = DifferingStage::kPredictions;
    d.text = "dataset and detections identical; predictions of " + joined(d.predictions_differ) +
             " differ" + machine_note + ": " +
             (d.build_differs     ? "the code of these methods changed"
              : d.machine_differs ? "the same csrd build computes them differently on this CPU"
                                  : "with the same csrd build on the same CPU, so these "
                                    "methods are not deterministic");
  } else {
    d.stage = DifferingStage::kNone;
    d.text = "dataset, detections and every method's predictions identical to the baseline's" +
             machine_note + ": the evaluation changed";
  }
  if (!d.predictions_unknown.empty())
    d.text += " (no baseline fingerprint for " + joined(d.predictions_unknown) + ")";
  return d;
}

}  // namespace csrd
