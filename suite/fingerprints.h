// Fingerprints of a bench run's stages: SHA-256s of the dataset's files, of the
// detections and of every method's predictions, plus the machine and csrd build that
// made them. A regression baseline stores them, and when a metric moves the comparison
// first says which stage's bytes differ from the baseline's: different data (dataset or
// detections) is a different question from "the code of a method got worse".
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/dataset_manifest.h"
#include "core/json_io.h"
#include "suite/bench.h"

namespace csrd {

struct BenchFingerprints {
  std::string dataset;                             // dataset_fingerprint of the manifest
  std::string detections;                          // SHA-256 of the detections file ...
  std::string detection_ids;                       // ... and of its id sidecar
  std::map<std::string, std::string> predictions;  // method -> SHA-256 of its predictions
  std::string machine;  // cpu_features() of the machine that ran the bench
  std::string version;  // CSRD_VERSION
  std::string build;    // identity of the csrd executable (bench_build_identity)
};

// SHA-256 over the manifest's "<path> <sha256>" lines of every file of every frame, sorted
// by path: it changes when any byte of any image, depth, id or annotation file does.
std::string dataset_fingerprint(const DatasetManifest& manifest);

// Hashes the files a bench run used and made, on this machine and build.
BenchFingerprints bench_fingerprints(const BenchResult& result);

// {"dataset", "detections": {"file", "ids"}, "predictions": {method: sha},
//  "machine": {"cpu"}, "build": {"version", "id"}}
Json fingerprints_json(const BenchFingerprints& fingerprints);
BenchFingerprints read_fingerprints(const JsonView& v);  // InputError naming file + field

// The first stage whose bytes differ from the baseline's.
enum class DifferingStage { kUnknown, kNone, kDataset, kDetections, kPredictions };

struct InputsDiagnosis {
  DifferingStage stage = DifferingStage::kUnknown;  // kUnknown: no baseline fingerprints
  bool dataset_differs = false, detections_differ = false;
  std::vector<std::string> predictions_differ;   // methods whose predictions bytes changed
  std::vector<std::string> predictions_unknown;  // methods the baseline has no hash of
  std::string baseline_machine, machine;
  bool machine_differs = false, build_differs = false;
  std::string text;  // one line for the regression report
};

// Compares this run's fingerprints with the baseline's (none: a baseline recorded before
// csrd kept them). Pure: callable without running a bench.
InputsDiagnosis diagnose_inputs(const std::optional<BenchFingerprints>& baseline,
                                const BenchFingerprints& now);

}  // namespace csrd
