#include "pipeline/registration_params.h"

#include <functional>
#include <limits>
#include <sstream>
#include <utility>

namespace csrd {
namespace {

using Setter = std::function<void(RegistrationParams&, const JsonView&)>;

struct ParamField {
  std::string key;  // "ray_noise/floor_m" for members of the noise model
  Setter set;
};

constexpr double kInf = std::numeric_limits<double>::infinity();

double in_range(const JsonView& v, double lo, double hi) {
  const double x = v.as_number();
  if (x < lo || x > hi) {
    std::ostringstream m;
    m << "value " << x << " is out of range [" << lo << ", " << hi << "]";
    v.fail(m.str());
  }
  return x;
}

template <typename Owner>
ParamField number(std::string key, double Owner::*member, double lo, double hi,
                  Owner& (*owner)(RegistrationParams&)) {
  return {std::move(key), [=](RegistrationParams& p, const JsonView& v) {
            owner(p).*member = in_range(v, lo, hi);
          }};
}
RegistrationParams& self(RegistrationParams& p) { return p; }
RayNoiseModel& noise(RegistrationParams& p) { return p.ray_noise; }

ParamField num(std::string key, double RegistrationParams::*member, double lo, double hi) {
  return number<RegistrationParams>(std::move(key), member, lo, hi, &self);
}
ParamField noise_num(std::string key, double RayNoiseModel::*member, double lo, double hi) {
  return number<RayNoiseModel>("ray_noise/" + key, member, lo, hi, &noise);
}
ParamField integer(std::string key, int RegistrationParams::*member, int lo, int hi) {
  return {std::move(key), [=](RegistrationParams& p, const JsonView& v) {
            const int x = v.as_int();
            if (x < lo || x > hi)
              v.fail("value " + std::to_string(x) + " is out of range [" + std::to_string(lo) +
                     ", " + std::to_string(hi) + "]");
            p.*member = x;
          }};
}
ParamField flag(std::string key, bool RegistrationParams::*member) {
  return {std::move(key),
          [=](RegistrationParams& p, const JsonView& v) { p.*member = v.as_bool(); }};
}
template <typename Enum>
ParamField choice(std::string key, Enum RegistrationParams::*member,
                  std::vector<std::pair<std::string, Enum>> names) {
  return {std::move(key), [=](RegistrationParams& p, const JsonView& v) {
            const std::string s = v.as_string();
            std::string known;
            for (const auto& [name, value] : names) {
              if (name == s) {
                p.*member = value;
                return;
              }
              known += (known.empty() ? "" : ", ") + name;
            }
            v.fail("'" + s + "' is not one of: " + known);
          }};
}

const std::vector<ParamField>& fields() {
  using P = RegistrationParams;
  using N = RayNoiseModel;
  static const std::vector<ParamField> list = {
      choice("estimator", &P::estimator,
             {{"sam", PoseEstimator::kSam},
              {"consensus", PoseEstimator::kConsensus},
              {"rigid_consensus", PoseEstimator::kRigidConsensus}}),
      choice("selection", &P::selection,
             {{"centroid", CameraSelection::kCentroid},
              {"max", CameraSelection::kMax},
              {"random", CameraSelection::kRandom}}),
      choice("matching", &P::matching,
             {{"constrained", MultiViewMatching::kConstrained},
              {"no_constraints", MultiViewMatching::kNoConstraints},
              {"pairwise", MultiViewMatching::kPairwise},
              {"greedy_merge", MultiViewMatching::kGreedyMerge}}),
      integer("top_k", &P::top_k, 1, 100),
      num("max_distance_m", &P::max_distance_m, 0, kInf),
      num("min_similarity", &P::min_similarity, -1, 1),
      num("max_angle_deg", &P::max_angle_deg, 0, 180),
      flag("pose_tree", &P::pose_tree),
      num("consensus_radius_m", &P::consensus_radius_m, 0, 100),
      num("consensus_angle_deg", &P::consensus_angle_deg, 0, 180),
      num("consensus_min_similarity", &P::consensus_min_similarity, -1, 1),
      num("consensus_sigma_pos_m", &P::consensus_sigma_pos_m, 1e-6, 100),
      num("consensus_sigma_yaw_deg", &P::consensus_sigma_yaw_deg, 1e-6, 180),
      num("rigid_distance_tolerance_m", &P::rigid_distance_tolerance_m, 0, 100),
      num("rigid_min_separation_m", &P::rigid_min_separation_m, 0, 100),
      num("rigid_angle_deg", &P::rigid_angle_deg, 0, 180),
      flag("wearer_hypotheses", &P::wearer_hypotheses),
      num("wearer_radius_m", &P::wearer_radius_m, 0, 100),
      num("wearer_weight", &P::wearer_weight, 0, 100),
      num("match_similarity_weight_m", &P::match_similarity_weight_m, 0, 100),
      num("multiview_min_similarity", &P::multiview_min_similarity, -1, 1),
      num("merge_max_spread_m", &P::merge_max_spread_m, 0, 100),
      integer("joint_refinement_rounds", &P::joint_refinement_rounds, 0, 100),
      choice("fusion", &P::fusion,
             {{"centroid_member", SubjectFusion::kCentroidMember}, {"mean", SubjectFusion::kMean}}),
      {"ray_noise/enabled",
       [](RegistrationParams& p, const JsonView& v) { p.ray_noise.enabled = v.as_bool(); }},
      noise_num("floor_m", &N::floor_m, 1e-6, 100),
      noise_num("along_per_m", &N::along_per_m, 0, 10),
      noise_num("cross_per_m", &N::cross_per_m, 0, 10),
      noise_num("match_scale_m", &N::match_scale_m, 0, 100),
      noise_num("consensus_scale_m", &N::consensus_scale_m, 0, 100),
  };
  return list;
}

void set_under(RegistrationParams& params, const JsonView& object, const std::string& prefix) {
  object.expect_object();
  for (const auto& [key, value] : object.json().items()) {
    const std::string full = prefix + key;
    const JsonView v = object.at(key);
    bool found = false;
    for (const ParamField& f : fields())
      if (f.key == full) {
        f.set(params, v);
        found = true;
        break;
      }
    if (found) continue;
    bool group = false;
    for (const ParamField& f : fields()) group |= f.key.rfind(full + "/", 0) == 0;
    if (group) {
      set_under(params, v, full + "/");
      continue;
    }
    std::string known;
    for (const auto& k : registration_param_keys()) known += (known.empty() ? "" : ", ") + k;
    v.fail("unknown registration parameter '" + full + "' (known: " + known + ")");
  }
}

}  // namespace

void set_registration_params(RegistrationParams& params, const JsonView& overrides) {
  set_under(params, overrides, "");
}

std::vector<std::string> registration_param_keys() {
  std::vector<std::string> keys;
  for (const ParamField& f : fields()) keys.push_back(f.key);
  return keys;
}

}  // namespace csrd
