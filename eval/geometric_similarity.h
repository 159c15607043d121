// CSRD-R geometric similarity (eval/README.md), for data without metric ground truth:
// the cosine between the max-normalised pairwise-distance matrices of the predicted
// subjects and of their ground-truth counterparts. Invariant to scale, rotation and
// reflection of the prediction.
#pragma once

#include <optional>
#include <vector>

#include "core/geometry.h"
#include "eval/subject_metrics.h"

namespace csrd {

// predicted[i] corresponds to truth[i]. nullopt for fewer than 2 points or when all
// points of either set coincide (nothing to compare). Range [0, 1].
std::optional<double> geometric_similarity(const std::vector<Vec2>& predicted,
                                           const std::vector<Vec2>& truth);

// The frame's value from the id protocol's subjects (those with a ground-truth id).
std::optional<double> frame_geometric_similarity(const IdProtocolFrame& frame);

struct GeoSimSummary {
  int frames_scored = 0;
  double mean_percent = kNaN;
};
GeoSimSummary summarize_geometric_similarity(const std::vector<std::optional<double>>& frames);

}  // namespace csrd
