// Self-supervised appearance metric (paper §3.5, pipeline/README.md): after
// registration, a spatial pseudo-similarity from the registered BEV (row-normalised
// inverse distance and inverse angle difference, mixed alpha = 0.5) supervises per-bin
// weights of the histogram similarity with an L2 loss. No ground truth is used: the
// targets come from the method's own registration.
#pragma once

#include <vector>

#include "pipeline/pipeline.h"

namespace csrd {

struct SelfSupervisionFrame {
  std::vector<ViewFeatures> views;  // features of the frame's views
  FrameRegistration registration;   // the method's own result on them
};

// P[i][j] between detections of views a and b, placed with the registration's poses.
MatX pseudo_similarity(const SelfSupervisionFrame& frame, int a, int b, double alpha);

struct SelfSupervisionOptions {
  int epochs = 200;
  double lr = 0.05;
  double alpha = 0.5;
};
// Per-bin weights (kAppearanceDims, >= 0, mean 1) minimising the L2 loss; `loss`
// receives the final mean squared error when not null.
VecX train_selfsup_weights(const std::vector<SelfSupervisionFrame>& frames,
                           const SelfSupervisionOptions& options, double* loss = nullptr);

// The same for the re-id network's embeddings (the views' `reid`, `dims` each): per-
// dimension weights (>= 0, mean 1) of their cosine, the loss on the network's calibrated
// similarity. It stands for the paper's fine-tuning of the network's last layer by the
// same loss.
VecX train_cnn_selfsup_weights(const std::vector<SelfSupervisionFrame>& frames, int dims,
                               const ReidCalibration& calibration,
                               const SelfSupervisionOptions& options, double* loss = nullptr);

}  // namespace csrd
