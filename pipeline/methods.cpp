#include "pipeline/methods.h"

#include <map>

#include "core/error.h"

namespace csrd {
namespace {

std::string cnn_variant(const std::string& base) {
  return "csrd: " + base +
         " with the re-id network's similarity (its own equal-odds gate) in place of the learned "
         "metric";
}

std::vector<MethodDefinition> definitions() {
  using P = RegistrationParams;
  return {
      // The paper's method and its ablations associate with the re-id network, fine-tuned by
      // self-supervision (paper §3.5); bevsee-cnn is the network alone (paper Table 3's
      // baseline), bevsee-hist the self-supervised histograms that stood in for it.
      {"bevsee", "",
       "paper method: SAM top-3, centroid selection, constrained matching; re-id network "
       "fine-tuned by self-supervision",
       MethodGates::kCnnSelfSupervised, nullptr},
      {"bevsee-max", "bevsee", "ablation: camera from the most similar pair", MethodGates::kDefault,
       [](P& p) { p.selection = CameraSelection::kMax; }},
      {"bevsee-random", "bevsee", "ablation: camera from a random candidate (seeded)",
       MethodGates::kDefault, [](P& p) { p.selection = CameraSelection::kRandom; }},
      {"bevsee-pairwise", "bevsee",
       "ablation: every view matched to the reference only (no cross-view graph)",
       MethodGates::kDefault, [](P& p) { p.matching = MultiViewMatching::kPairwise; }},
      {"bevsee-noconstraints", "bevsee",
       "ablation: union-find clusters without the hierarchical split", MethodGates::kDefault,
       [](P& p) { p.matching = MultiViewMatching::kNoConstraints; }},
      {"bevsee-cnn", "",
       "paper Table 3 baseline: bevsee with the supervised re-id network alone (no "
       "self-supervision)",
       MethodGates::kCnn, nullptr},
      {"bevsee-hist", "",
       "bevsee with self-supervised HSV histogram weights in place of the re-id network",
       MethodGates::kSelfSupervisedHist, nullptr},
      {"bevsee-noselfsup", "", "association baseline: untrained HSV histogram similarity",
       MethodGates::kHistogram, nullptr},
      {"bevsee-reid", "",
       "paper method with a re-id metric learned on the train split (XQDA over the histograms) "
       "in place of self-supervision, as the paper's re-id network is supervised",
       MethodGates::kLearnedMetric, nullptr},
      {"oracle-ids", "", "ORACLE upper bound: association from the id sidecar (ground truth)",
       MethodGates::kOracleIds,
       [](P& p) {
         p.min_similarity = 0.5;
         p.max_distance_m = 1e9;
         p.max_angle_deg = 180;
       }},
      {"csrd-consensus", "", "csrd: consensus over all pairs + least-squares rigid refinement",
       MethodGates::kDefault, [](P& p) { p.estimator = PoseEstimator::kConsensus; }},
      {"csrd-rigid", "",
       "csrd: consensus over single pairs and two-pair rigid fits (rotation from positions) "
       "+ least-squares refinement",
       MethodGates::kDefault,
       [](P& p) {
         p.estimator = PoseEstimator::kRigidConsensus;
         // Chosen on the train split (Cam.Pos@1 over radii 0.7 ... 3 m; csrd2 crowd, 150 frames).
         p.consensus_radius_m = 2.5;
         p.pose_tree = false;
       }},
      {"csrd-rigid-tree", "csrd-rigid",
       "csrd: csrd-rigid over every view pair, poses chained along a maximum spanning tree "
       "of the pairs' inlier scores (same as csrd-rigid for two views)",
       MethodGates::kDefault, [](P& p) { p.pose_tree = true; }},
      {"csrd-reid", "csrd-rigid-tree",
       "csrd: csrd-rigid-tree with the re-id metric learned on the train split; two-view "
       "matching ordered by distance minus a tuned weight times the similarity",
       MethodGates::kLearnedMetricRigid, nullptr},
      {"csrd-reid-cnn", "csrd-reid", cnn_variant("csrd-reid"), MethodGates::kCnn, nullptr},
      {"csrd-greedy", "csrd-reid",
       "csrd: csrd-reid with many views matched by greedy constrained merging (no two "
       "members from one view, every member pair within the distance gate) instead of "
       "union-find + split (same as csrd-reid for two views)",
       MethodGates::kDefault,
       [](P& p) {
         p.matching = MultiViewMatching::kGreedyMerge;
         p.multiview_min_similarity = -1;
         // Chosen on a five-view set of another seed (csrd5 --seed 77, frames 0-119) over
         // 2, 3, 4 m and unbounded: 4 m is the smallest with the best F1 and Match.MODA.
         p.merge_max_spread_m = 4.0;
       }},
      {"csrd-joint", "csrd-greedy",
       "csrd: csrd-greedy, then every view's pose refined jointly against the subjects it "
       "shares with all other views, the subjects matched again and fused by their mean "
       "(same as csrd-reid for two views)",
       MethodGates::kDefault,
       [](P& p) {
         // Chosen on the seed-77 five-view set over 1, 2, 3 rounds by Cam.Pos.Avg (1.154,
         // 1.144, 1.133 m against 1.340 m for csrd-greedy).
         p.joint_refinement_rounds = 3;
         // Mean fusion against the paper's centroid member on the seed-77 set: Sub.Pos.Avg
         // 0.802 -> 0.770 m, Sub.Ori.Avg 18.8 -> 16.5 deg, Sub.Ori@10 50.7 -> 58.5.
         p.fusion = SubjectFusion::kMean;
       }},
      {"csrd-wearer", "csrd-joint",
       "csrd: csrd-joint, and every pairwise consensus also tries 'this detection wears the "
       "other camera' (alone and for both cameras at once), counts a detection at each "
       "camera centre as an inlier and fits it to that centre in the refinement",
       MethodGates::kDefault,
       [](P& p) {
         // Cameras are worn by people: wearer hypotheses, inliers and refinement terms in
         // every pairwise consensus. Radius and weight chosen on csrd2's train split (600
         // crowd frames) over 1 / 1.5 / 2 m x 0.7 / 1 / 1.3 by Cam.Pos.Avg: 1.5 m and 1
         // (2.11 m, Cam.Pos@1 61.7, against 2.47 m and 51.7 for csrd-reid).
         p.wearer_hypotheses = true;
         p.wearer_radius_m = 1.5;
         p.wearer_weight = 1.0;
       }},
      {"csrd-ray", "csrd-wearer",
       "csrd: csrd-wearer with ray-aware noise: pose refinements weighted by each point's "
       "covariance (large along its viewing ray, small across it), consensus inliers and "
       "subject matching by Mahalanobis distance, subjects fused by the information-weighted "
       "mean (two views: near the rays' intersection)",
       MethodGates::kDefault,
       [](P& p) {
         p.ray_noise.enabled = true;
         // The noise model's shape is LocoNet's measured error (`csrd train --evaluate-only`
         // on an unseen annotation set, seed 9: along the ray 6 % of the distance, across it
         // 0.05 m); floor, Mahalanobis scales and the cross term chosen on csrd2's train
         // split (600 frames: floor 0.05-0.5 m x along 0.04-0.12 x cross 0-0.02, then the two
         // scales over 0.3-1.6 m) together with the five-view seed-77 set (csrd5 --seed 77,
         // frames 0-119): the matching scale by association F1 (0 / 0.5 / 0.7: 82.6 / 83.4 /
         // 83.9 on train, 92.6 / 93.3 / 93.6 on seed 77), the others by Cam.Pos.Avg relative
         // to csrd-wearer summed over the two sets. Consensus scale 0.7 and 1.0 tie there
         // (1.600, 1.589); 0.7 is better on the train split (1.915 against 2.085 m;
         // csrd-wearer 2.106), 1.0 on seed 77 (0.603 against 0.695 m; csrd-wearer 1.006).
         p.ray_noise.floor_m = 0.2;
         p.ray_noise.along_per_m = 0.06;
         p.ray_noise.cross_per_m = 0.01;
         p.ray_noise.match_scale_m = 0.7;
         p.ray_noise.consensus_scale_m = 0.7;
       }},
      {"csrd-ray-cnn", "csrd-ray", cnn_variant("csrd-ray"), MethodGates::kCnn, nullptr},
  };
}

// Sets the appearance similarity and its gates; `requested` names the method in errors.
void apply_gates(MethodGates gates, const std::string& requested, const TunedParams& t,
                 MethodSpec& m) {
  RegistrationParams& p = m.params;
  const bool has_selfsup = t.selfsup_weights.size() == kAppearanceDims;
  switch (gates) {
    case MethodGates::kDefault:
      m.appearance = has_selfsup ? AppearanceMode::kSelfSupervised : AppearanceMode::kHistogram;
      p.min_similarity = has_selfsup ? t.selfsup_min_similarity : t.min_similarity;
      p.max_angle_deg = has_selfsup ? t.selfsup_max_angle_deg : t.max_angle_deg;
      return;
    case MethodGates::kHistogram:
      m.appearance = AppearanceMode::kHistogram;
      p.min_similarity = t.min_similarity;
      p.max_angle_deg = t.max_angle_deg;
      return;
    case MethodGates::kSelfSupervisedHist:
      if (!has_selfsup)
        throw InputError("command line", "--method",
                         requested +
                             " needs the self-supervised histogram weights (csrd tune "
                             "--selfsup); use bevsee-noselfsup for the untrained baseline");
      m.appearance = AppearanceMode::kSelfSupervised;
      p.min_similarity = t.selfsup_min_similarity;
      p.max_angle_deg = t.selfsup_max_angle_deg;
      return;
    case MethodGates::kLearnedMetric:
      m.appearance = AppearanceMode::kLearnedMetric;
      p.min_similarity = t.reid_min_similarity;
      p.max_angle_deg = t.reid_max_angle_deg;
      return;
    case MethodGates::kLearnedMetricRigid:
      m.appearance = AppearanceMode::kLearnedMetric;
      p.min_similarity = t.reid_rigid_min_similarity;
      p.consensus_min_similarity = t.reid_rigid_consensus_min_similarity;
      p.max_angle_deg = t.reid_max_angle_deg;
      p.match_similarity_weight_m = t.reid_rigid_match_similarity_weight_m;
      p.multiview_min_similarity = t.reid_rigid_multiview_min_similarity;
      return;
    case MethodGates::kCnn:
      // Both similarities are calibrated probabilities, so a base's consensus gate and
      // matching weight carry over; the matching gate is the network's own.
      if (!t.reid_network)
        throw InputError("command line", "--method",
                         requested + " needs the re-id network (csrd tune --cnn)");
      m.appearance = AppearanceMode::kCnn;
      p.min_similarity = t.cnn_min_similarity;
      p.max_angle_deg = t.cnn_max_angle_deg;
      return;
    case MethodGates::kCnnSelfSupervised:
      if (!t.reid_network || t.cnn_selfsup_weights.size() == 0)
        throw InputError("command line", "--method",
                         requested +
                             " needs the re-id network and its self-supervised weights (csrd "
                             "tune --cnn); bevsee-hist and bevsee-noselfsup run without them");
      m.appearance = AppearanceMode::kCnnSelfSupervised;
      p.min_similarity = t.cnn_selfsup_min_similarity;
      p.max_angle_deg = t.cnn_selfsup_max_angle_deg;
      return;
    case MethodGates::kOracleIds:
      m.appearance = AppearanceMode::kOracleIds;
      return;
  }
}

MethodSpec resolve(const MethodDefinition& d, const std::string& requested,
                   const TunedParams& tuned) {
  MethodSpec m;
  if (d.base.empty()) {
    m.params.min_similarity = tuned.min_similarity;
    m.params.max_angle_deg = tuned.max_angle_deg;
    m.params.consensus_min_similarity = tuned.consensus_min_similarity;
    apply_gates(MethodGates::kDefault, requested, tuned, m);
  } else {
    m = resolve(find_method(d.base), requested, tuned);
  }
  if (d.gates != MethodGates::kDefault) apply_gates(d.gates, requested, tuned, m);
  if (d.set) d.set(m.params);
  m.name = d.name;
  m.description = d.description;
  return m;
}

}  // namespace

const std::vector<MethodDefinition>& method_definitions() {
  static const std::vector<MethodDefinition> list = [] {
    std::vector<MethodDefinition> defs = definitions();
    // A base must be defined before the methods that extend it (no cycles, no typos).
    std::map<std::string, bool> seen;
    for (const MethodDefinition& d : defs) {
      CSRD_CHECK(!seen.count(d.name), "method '" + d.name + "' defined twice");
      CSRD_CHECK(d.base.empty() || seen.count(d.base),
                 "method '" + d.name + "' extends '" + d.base + "', not defined before it");
      seen[d.name] = true;
    }
    return defs;
  }();
  return list;
}

const std::vector<std::string>& method_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const MethodDefinition& d : method_definitions()) n.push_back(d.name);
    return n;
  }();
  return names;
}

const MethodDefinition& find_method(const std::string& name, const std::string& field) {
  for (const MethodDefinition& d : method_definitions())
    if (d.name == name) return d;
  std::string list;
  for (const auto& n : method_names()) list += (list.empty() ? "" : ", ") + n;
  throw InputError("command line", field, "unknown method '" + name + "' (known: " + list + ")");
}

MethodSpec method_spec(const std::string& name, const TunedParams& tuned) {
  const MethodSpec m = resolve(find_method(name), name, tuned);
  if (m.appearance == AppearanceMode::kLearnedMetric && tuned.reid_metric.empty())
    throw InputError("command line", "--method",
                     name +
                         " needs the learned re-id metric (csrd tune --reid writes it into the "
                         "registration parameters)");
  return m;
}

}  // namespace csrd
