// SAM — relative camera pose candidates (pipeline/README.md) and the camera
// selection: top-K most similar one-to-one pairs, one rigid BEV transform per
// pair, and the choice among the candidates (centroid / max / random).
#pragma once

#include <vector>

#include "core/rng.h"
#include "pipeline/loconet.h"
#include "pipeline/mlp.h"

namespace csrd {

struct CandidatePair {
  int ref = 0, unr = 0;  // detection indices in the two views
  double similarity = 0;
};

// Pose of the unregistered camera in the reference ego frame; as a transform it maps
// points of the unregistered ego frame into the reference one.
struct RelativePose {
  double x = 0, y = 0, yaw_deg = 0;
};

// Sorts all (i, j) by S(i, j) descending (ties: lower i, then lower j) and accepts a
// pair greedily when neither detection is used, up to k pairs.
std::vector<CandidatePair> top_k_pairs(const MatX& similarity, int k);

// δθ = yaw_ref − yaw_unr, δ = p_ref − R(δθ)·p_unr.
RelativePose pose_from_pair(const BevPoint& ref, const BevPoint& unr);
BevPoint transform_point(const RelativePose& pose, const BevPoint& p);
// a ∘ b: the pose of b's frame in the frame that a is expressed in; and the inverse.
RelativePose compose(const RelativePose& a, const RelativePose& b);
RelativePose inverse(const RelativePose& a);

enum class CameraSelection { kCentroid, kMax, kRandom };
// Index into `candidates` (ordered by similarity, most similar first). Centroid: the
// candidate nearest the mean position; max: the first; random: uniform from `rng`.
int select_candidate(const std::vector<RelativePose>& candidates, CameraSelection selection,
                     Rng& rng);

// Paper Eq. 4, the camera loss of the candidates against the true pose (for reports).
double camera_loss(const std::vector<RelativePose>& candidates, const RelativePose& truth);

}  // namespace csrd
