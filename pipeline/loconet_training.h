// `csrd train` as a library call: LocoNet's supervised pre-training on the train split of
// one or more datasets (samples from the annotations and the id sidecar: training is
// where the pipeline may read ground truth), optionally followed by the paper's camera-loss
// fine-tuning, with held-out errors and the provenance stored in the weights' header.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/json_io.h"
#include "core/split.h"
#include "pipeline/camera_loss_training.h"
#include "pipeline/loconet.h"

namespace csrd {

struct LocoNetTrainSource {
  std::filesystem::path dataset;
  std::filesystem::path detections;  // its id sidecar beside it
};

struct LocoNetTrainRequest {
  std::vector<LocoNetTrainSource> sources;
  Split split = "train";
  int val_every = 10;  // hold out frames with frame % N == 0 for the report (0 = none)
  LocoNetTrainOptions train;
  std::filesystem::path init;  // start from these weights instead of pre-training
  bool evaluate_only = false;  // with init: evaluate the weights, train nothing
  CameraLossOptions camera;
  bool camera_finetune = false;  // then fine-tune with the camera loss
};

// Held-out errors of one stage's weights (all samples when nothing is held out).
struct LocoNetHeldout {
  LocoNetEval samples;
  CameraPairEval pairs;
  Json json() const;  // what the weights' header stores under "heldout"
};

struct LocoNetTrainProgress {
  std::function<void(size_t train, size_t held_out, size_t pairs, size_t held_out_pairs)> samples;
  std::function<void(const std::string& stage, int epoch, int epochs, double loss)> epoch;
  // stage: "pre-trained", "initial" (the --init weights) or "camera-loss".
  std::function<void(const std::string& stage, const LocoNetHeldout& heldout)> evaluated;
};

struct LocoNetTrainResult {
  LocoNet net;           // its info() holds the provenance
  std::string preset;    // of the first dataset
  bool trained = false;  // false after evaluate_only
};

// InputErrors name the flag they come from (--dataset, --init, --camera-loss-epochs).
LocoNetTrainResult train_loconet_on_datasets(const LocoNetTrainRequest& request,
                                             const LocoNetTrainProgress& progress = {});

}  // namespace csrd
