// Metric III, multi-view association (eval/README.md): over every pair of detections in
// different views of a frame, "predicted positive" = same predicted subject, "true" =
// same ground-truth id. Reported as the mean over frames (the authors') and pooled.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "core/detections.h"
#include "core/predictions.h"
#include "eval/error_stats.h"

namespace csrd {

struct PairCounts {
  int64_t tp = 0, fp = 0, fn = 0;
  void add(const PairCounts& o) {
    tp += o.tp;
    fp += o.fp;
    fn += o.fn;
  }
};

struct PrfPercent {
  double precision = kNaN, recall = kNaN, f1 = kNaN;
};

// The frame rule: no true and no predicted pairs -> skipped (nullopt); only one of the
// two -> all three are 0.
std::optional<PrfPercent> frame_prf(const PairCounts& c);
// Plain ratios (NaN when undefined), for pooled counts.
PrfPercent pooled_prf(const PairCounts& c);

struct AssociationFrame {
  int frame = 0;
  PairCounts counts;
  std::map<std::pair<int, int>, PairCounts> by_view_pair;  // (u, w), u < w
};

// `ids` lists every detection of the frame (the sidecar); prediction may be null.
AssociationFrame score_association(int frame, const FramePrediction* prediction,
                                   const FrameDetectionIds& ids);

struct AssociationSummary {
  int frames = 0, frames_scored = 0;
  PrfPercent frame_mean;  // mean of the per-frame values over scored frames
  PairCounts pooled;
  PrfPercent pooled_prf;
};
AssociationSummary summarize_association(const std::vector<AssociationFrame>& frames);

}  // namespace csrd
