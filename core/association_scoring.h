// Multi-view association scoring: over every pair of detections in different views of a
// frame, "predicted positive" = same predicted subject, "true" = same ground-truth id.
// Reported as the mean over frames (the authors') and pooled. One implementation for the
// metric (eval, in percent) and for threshold tuning on the train split (pipeline, as
// fractions); eval/README.md defines it.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "core/detections.h"
#include "core/predictions.h"

namespace csrd {

struct PairCounts {
  int64_t tp = 0, fp = 0, fn = 0;
  void add(const PairCounts& o) {
    tp += o.tp;
    fp += o.fp;
    fn += o.fn;
  }
};

// Precision, recall and F1 as ratios times `scale`: kPercent or kFraction.
constexpr double kPercent = 100.0, kFraction = 1.0;
struct Prf {
  double precision = std::numeric_limits<double>::quiet_NaN();
  double recall = std::numeric_limits<double>::quiet_NaN();
  double f1 = std::numeric_limits<double>::quiet_NaN();
};

// The frame rule: no true and no predicted pairs -> skipped (nullopt); only one of the
// two -> all three are 0.
std::optional<Prf> frame_prf(const PairCounts& c, double scale = kPercent);
// Plain ratios (NaN when undefined), for pooled counts.
Prf pooled_prf(const PairCounts& c, double scale = kPercent);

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
  Prf frame_mean;  // mean of the per-frame values over scored frames
  PairCounts pooled;
  Prf pooled_prf;
};
AssociationSummary summarize_association(const std::vector<AssociationFrame>& frames,
                                         double scale = kPercent);

}  // namespace csrd
