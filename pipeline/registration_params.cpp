#include "pipeline/registration_params.h"

#include <functional>
#include <utility>

namespace csrd {
namespace {

using Setter = std::function<void(RegistrationParams&, const JsonView&)>;

struct ParamField {
  std::string key;  // "<stage>/<member>", as nested in JSON
  Setter set;
};

// `Stage` is the option struct a key belongs to, `stage` how to reach it.
template <typename Stage>
using StageOf = Stage& (*)(RegistrationParams&);

template <typename Stage>
ParamField number(const char* group, const char* key, double Stage::*m, StageOf<Stage> stage) {
  return {std::string(group) + "/" + key,
          [=](RegistrationParams& p, const JsonView& v) { stage(p).*m = v.as_number(); }};
}
template <typename Stage>
ParamField integer(const char* group, const char* key, int Stage::*m, StageOf<Stage> stage) {
  return {std::string(group) + "/" + key,
          [=](RegistrationParams& p, const JsonView& v) { stage(p).*m = v.as_int(); }};
}
template <typename Stage>
ParamField flag(const char* group, const char* key, bool Stage::*m, StageOf<Stage> stage) {
  return {std::string(group) + "/" + key,
          [=](RegistrationParams& p, const JsonView& v) { stage(p).*m = v.as_bool(); }};
}
template <typename Stage, typename Enum>
ParamField choice(const char* group, const char* key, Enum Stage::*m, StageOf<Stage> stage,
                  std::vector<std::pair<std::string, Enum>> names) {
  return {std::string(group) + "/" + key, [=](RegistrationParams& p, const JsonView& v) {
            const std::string s = v.as_string();
            std::string known;
            for (const auto& [name, value] : names) {
              if (name == s) {
                stage(p).*m = value;
                return;
              }
              known += (known.empty() ? "" : ", ") + name;
            }
            v.fail("'" + s + "' is not one of: " + known);
          }};
}

ObservationOptions& observation(RegistrationParams& p) { return p.observation; }
PoseOptions& pose(RegistrationParams& p) { return p.pose; }
RefinementOptions& refinement(RegistrationParams& p) { return p.refinement; }
MatchingOptions& matching(RegistrationParams& p) { return p.matching; }
FusionOptions& fusion(RegistrationParams& p) { return p.fusion; }
RayNoiseModel& noise(RegistrationParams& p) { return p.ray_noise; }

const std::vector<ParamField>& fields() {
  using P = PoseOptions;
  using R = RefinementOptions;
  using M = MatchingOptions;
  using N = RayNoiseModel;
  static const std::vector<ParamField> list = {
      choice("observation", "subjects", &ObservationOptions::subjects, &observation,
             {{"loconet", SubjectSource::kLocoNet},
              {"truth", SubjectSource::kTruth},
              {"truth_yaw", SubjectSource::kTruthYaw}}),
      flag("observation", "crop_facing", &ObservationOptions::crop_facing, &observation),
      number("observation", "crop_facing_weight", &ObservationOptions::crop_facing_weight,
             &observation),
      choice("pose", "estimator", &P::estimator, &pose,
             {{"sam", PoseEstimator::kSam},
              {"consensus", PoseEstimator::kConsensus},
              {"rigid_consensus", PoseEstimator::kRigidConsensus},
              {"truth", PoseEstimator::kTruth}}),
      choice("pose", "selection", &P::selection, &pose,
             {{"centroid", CameraSelection::kCentroid},
              {"max", CameraSelection::kMax},
              {"random", CameraSelection::kRandom}}),
      integer("pose", "top_k", &P::top_k, &pose),
      flag("pose", "pose_tree", &P::pose_tree, &pose),
      number("pose", "consensus_radius_m", &P::consensus_radius_m, &pose),
      number("pose", "consensus_angle_deg", &P::consensus_angle_deg, &pose),
      number("pose", "consensus_min_similarity", &P::consensus_min_similarity, &pose),
      number("pose", "rigid_distance_tolerance_m", &P::rigid_distance_tolerance_m, &pose),
      number("pose", "rigid_min_separation_m", &P::rigid_min_separation_m, &pose),
      number("pose", "rigid_angle_deg", &P::rigid_angle_deg, &pose),
      flag("pose", "wearer_hypotheses", &P::wearer_hypotheses, &pose),
      number("pose", "wearer_radius_m", &P::wearer_radius_m, &pose),
      number("pose", "wearer_weight", &P::wearer_weight, &pose),
      number("refinement", "sigma_pos_m", &R::sigma_pos_m, &refinement),
      number("refinement", "sigma_yaw_deg", &R::sigma_yaw_deg, &refinement),
      integer("refinement", "joint_rounds", &R::joint_rounds, &refinement),
      choice("matching", "method", &M::method, &matching,
             {{"constrained", MultiViewMatching::kConstrained},
              {"no_constraints", MultiViewMatching::kNoConstraints},
              {"pairwise", MultiViewMatching::kPairwise},
              {"greedy_merge", MultiViewMatching::kGreedyMerge}}),
      number("matching", "max_distance_m", &M::max_distance_m, &matching),
      number("matching", "min_similarity", &M::min_similarity, &matching),
      number("matching", "max_angle_deg", &M::max_angle_deg, &matching),
      number("matching", "similarity_weight_m", &M::similarity_weight_m, &matching),
      number("matching", "multiview_min_similarity", &M::multiview_min_similarity, &matching),
      number("matching", "merge_max_spread_m", &M::merge_max_spread_m, &matching),
      choice("fusion", "method", &FusionOptions::method, &fusion,
             {{"centroid_member", SubjectFusion::kCentroidMember}, {"mean", SubjectFusion::kMean}}),
      flag("ray_noise", "enabled", &N::enabled, &noise),
      number("ray_noise", "floor_m", &N::floor_m, &noise),
      number("ray_noise", "along_per_m", &N::along_per_m, &noise),
      number("ray_noise", "cross_per_m", &N::cross_per_m, &noise),
      number("ray_noise", "match_scale_m", &N::match_scale_m, &noise),
      number("ray_noise", "consensus_scale_m", &N::consensus_scale_m, &noise),
  };
  return list;
}

std::string known_keys() {
  std::string known;
  for (const auto& k : registration_param_keys()) known += (known.empty() ? "" : ", ") + k;
  return known;
}

}  // namespace

void set_registration_params(RegistrationParams& params, const JsonView& overrides) {
  overrides.expect_object();
  for (const auto& [group, members] : overrides.json().items()) {
    const JsonView g = overrides.at(group);
    if (!members.is_object())
      g.fail("expected an object of the stage's parameters (known: " + known_keys() + ")");
    for (const auto& [key, value] : members.items()) {
      const std::string full = group + "/" + key;
      bool found = false;
      for (const ParamField& f : fields())
        if (f.key == full) {
          f.set(params, g.at(key));
          found = true;
          break;
        }
      if (!found)
        g.at(key).fail("unknown registration parameter '" + full + "' (known: " + known_keys() +
                       ")");
    }
  }
  if (const std::string why = params.check(); !why.empty())
    overrides.fail("registration parameters: " + why);
}

std::vector<std::string> registration_param_keys() {
  std::vector<std::string> keys;
  for (const ParamField& f : fields()) keys.push_back(f.key);
  return keys;
}

}  // namespace csrd
