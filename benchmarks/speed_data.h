// The frames every speed benchmark runs on: one small generated dataset (csrd5 preset by
// default, full-resolution images so the pipeline's appearance features see real crops),
// its simulated detections, the pipeline's features and bevsee's predictions on it, and
// the generator's in-memory scenes of the same frames for the render benchmarks.
//
// The dataset is generated once into a cache folder (reused while its dataset id
// matches) or read from --dataset DIR; everything else is computed once per run.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/annotation.h"
#include "core/dataset_manifest.h"
#include "core/detections.h"
#include "core/predictions.h"
#include "generator/detector_model.h"
#include "generator/frame_builder.h"
#include "pipeline/methods.h"
#include "pipeline/pipeline.h"
#include "pipeline/self_supervision.h"

namespace csrd::speed {

struct SpeedOptions {
  std::filesystem::path dataset;  // existing dataset; empty = generate into cache_dir
  std::filesystem::path cache_dir;
  std::string preset = "csrd5";
  int frames = 4;
  std::vector<std::string> set;  // --set overrides of the generated config
};

// Where the generated dataset is cached: $CSRD_SPEED_CACHE, else <tmp>/csrd-speed-cache.
std::filesystem::path default_cache_dir();

struct SpeedData {
  std::filesystem::path root;  // dataset folder
  DatasetManifest manifest;
  SceneConfig config;
  std::vector<FrameAnnotation> annotations;  // every frame of the dataset, frame order
  DetectorParams detector;
  DetectionSet detections;
  DetectionIdSet detection_ids;

  // The pipeline's inputs and what it computes on them (bevsee, self-supervised weights).
  std::string model_preset;  // whose LocoNet / tuned parameters were loaded
  LocoNet loconet;
  TunedParams tuned;
  MethodSpec bevsee;
  std::vector<FrameInputs> inputs;
  std::vector<std::vector<BgrImage>> images;  // decoded, per frame and view of inputs
  std::vector<std::vector<ViewFeatures>> features;
  std::vector<FrameObservation> observations;
  std::vector<SelfSupervisionFrame> selfsup_frames;
  Predictions predictions;  // bevsee

  // Scenes of the same frames as the generator builds them (people posed, Embree
  // scene committed), for the render benchmarks.
  std::unique_ptr<FrameBuilder> builder;
  std::vector<BuiltFrame> built;
  size_t images_per_frame() const;  // first-person views + top
};

// Builds (or reuses) everything once; later calls return the same object.
const SpeedData& speed_data(const SpeedOptions& options);
const SpeedData& speed_data();  // after the first call

}  // namespace csrd::speed
