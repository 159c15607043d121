// Shared fixture of the training and tuning tests: 8 generated csrd2 train frames
// (annotations only) and the pifpaf model's detections with their id sidecar, in a
// folder private to the test process.
#pragma once

#include <filesystem>
#include <string>

#include "core/dataset_files.h"
#include "core/dataset_manifest.h"
#include "core/detections.h"
#include "generator/detector_model.h"
#include "tests/generator/small_dataset.h"

namespace csrd::testing {

struct TrainFixture {
  std::filesystem::path dataset, detections, dir;  // dir: scratch space beside the detections
};

inline const TrainFixture& train_fixture() {
  static const TrainFixture f = [] {
    ConfigRequest r;
    r.preset = "csrd2";
    r.set = {"splits.train=8", "splits.test=0"};
    GenerateOptions options;
    options.images = false;
    TrainFixture x;
    x.dataset = generated_once(resolve_config(r), options, "csrd_train_");
    const DatasetManifest m = read_dataset_manifest(x.dataset);
    const DatasetDetections d =
        simulate_dataset_detections(read_dataset_frames(x.dataset, m, Split::all()),
                                    detector_params_for_model("pifpaf", "test"), m.seed);
    x.dir = fresh_dir("train_fixture", "work");
    std::filesystem::create_directories(x.dir);
    x.detections = x.dir / "detections.jsonl";
    write_detections_jsonl(x.detections, d.detections);
    write_detection_ids_jsonl(default_detection_ids_path(x.detections), d.ids);
    return x;
  }();
  return f;
}

}  // namespace csrd::testing
