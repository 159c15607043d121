#include "pipeline/methods.h"

#include <map>

#include "core/error.h"
#include "core/json_io.h"
#include "pipeline/registration_params.h"

namespace csrd {

// pipeline/methods.json's bytes (a file CMake generates from it).
extern const char kMethodsJson[];

namespace {

constexpr const char* kMethodsFile = "pipeline/methods.json";

const std::vector<std::pair<std::string, MethodGates>>& gate_names() {
  static const std::vector<std::pair<std::string, MethodGates>> names = {
      {"default", MethodGates::kDefault},
      {"histogram", MethodGates::kHistogram},
      {"selfsupervised_histogram", MethodGates::kSelfSupervisedHist},
      {"learned_metric", MethodGates::kLearnedMetric},
      {"learned_metric_rigid", MethodGates::kLearnedMetricRigid},
      {"cnn", MethodGates::kCnn},
      {"cnn_selfsupervised", MethodGates::kCnnSelfSupervised},
      {"oracle_ids", MethodGates::kOracleIds},
  };
  return names;
}

MethodGates parse_gates(const JsonView& v) {
  const std::string s = v.as_string();
  std::string known;
  for (const auto& [name, gates] : gate_names()) {
    if (name == s) return gates;
    known += (known.empty() ? "" : ", ") + name;
  }
  v.fail("unknown gates '" + s + "' (known: " + known + ")");
}

// The numbers among `params` ("ray_noise/floor_m" for nested ones): the tuned values,
// each of which needs a "chosen" note.
void numeric_keys(const Json& params, const std::string& prefix, std::vector<std::string>& out) {
  for (const auto& [key, value] : params.items()) {
    if (value.is_object())
      numeric_keys(value, prefix + key + "/", out);
    else if (value.is_number())
      out.push_back(prefix + key);
  }
}

bool has_key(const Json& params, const std::string& key) {
  const size_t slash = key.find('/');
  if (slash == std::string::npos) return params.contains(key);
  const std::string head = key.substr(0, slash);
  return params.contains(head) && params[head].is_object() &&
         has_key(params[head], key.substr(slash + 1));
}

// Sets the appearance similarity and its gates; `requested` names the method in errors.
void apply_gates(MethodGates gates, const std::string& requested, const TunedParams& t,
                 MethodSpec& m) {
  MatchingOptions& g = m.params.matching;
  auto use = [&](AppearanceMode mode, double min_similarity, double max_angle_deg) {
    m.appearance = mode;
    g.min_similarity = min_similarity;
    g.max_angle_deg = max_angle_deg;
  };
  const bool has_selfsup = t.selfsup_weights.size() == kAppearanceDims;
  switch (gates) {
    case MethodGates::kDefault:
      if (has_selfsup)
        use(AppearanceMode::kSelfSupervised, t.selfsup_min_similarity, t.selfsup_max_angle_deg);
      else
        use(AppearanceMode::kHistogram, t.min_similarity, t.max_angle_deg);
      return;
    case MethodGates::kHistogram:
      use(AppearanceMode::kHistogram, t.min_similarity, t.max_angle_deg);
      return;
    case MethodGates::kSelfSupervisedHist:
      if (!has_selfsup)
        throw InputError("command line", "--method",
                         requested +
                             " needs the self-supervised histogram weights (csrd tune "
                             "--selfsup); use bevsee-noselfsup for the untrained baseline");
      use(AppearanceMode::kSelfSupervised, t.selfsup_min_similarity, t.selfsup_max_angle_deg);
      return;
    case MethodGates::kLearnedMetric:
      use(AppearanceMode::kLearnedMetric, t.reid_min_similarity, t.reid_max_angle_deg);
      return;
    case MethodGates::kLearnedMetricRigid:
      use(AppearanceMode::kLearnedMetric, t.reid_rigid_min_similarity, t.reid_max_angle_deg);
      m.params.pose.consensus_min_similarity = t.reid_rigid_consensus_min_similarity;
      g.similarity_weight_m = t.reid_rigid_match_similarity_weight_m;
      g.multiview_min_similarity = t.reid_rigid_multiview_min_similarity;
      return;
    case MethodGates::kCnn:
      // Both similarities are calibrated probabilities, so a base's consensus gate and
      // matching weight carry over; the matching gate is the network's own.
      if (!t.reid_network)
        throw InputError("command line", "--method",
                         requested + " needs the re-id network (csrd tune --cnn)");
      use(AppearanceMode::kCnn, t.cnn_min_similarity, t.cnn_max_angle_deg);
      return;
    case MethodGates::kCnnSelfSupervised:
      if (!t.reid_network || t.cnn_selfsup_weights.size() == 0)
        throw InputError("command line", "--method",
                         requested +
                             " needs the re-id network and its self-supervised weights (csrd "
                             "tune --cnn); bevsee-hist and bevsee-noselfsup run without them");
      use(AppearanceMode::kCnnSelfSupervised, t.cnn_selfsup_min_similarity,
          t.cnn_selfsup_max_angle_deg);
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
    m.params.matching.min_similarity = tuned.min_similarity;
    m.params.matching.max_angle_deg = tuned.max_angle_deg;
    m.params.pose.consensus_min_similarity = tuned.consensus_min_similarity;
    apply_gates(MethodGates::kDefault, requested, tuned, m);
  } else {
    m = resolve(find_method(d.base), requested, tuned);
  }
  if (d.gates != MethodGates::kDefault) apply_gates(d.gates, requested, tuned, m);
  set_registration_params(m.params, JsonView(d.params, kMethodsFile, "/" + d.name + "/params"));
  m.name = d.name;
  m.description = d.description;
  return m;
}

}  // namespace

std::vector<MethodDefinition> parse_method_definitions(const Json& json, const std::string& file) {
  const JsonView root(json, file);
  root.expect_object();
  if (root.at("format").as_string() != "csrd-methods 1")
    root.at("format").fail("expected \"csrd-methods 1\"");
  const JsonView list = root.at("methods");
  std::vector<MethodDefinition> defs;
  std::map<std::string, size_t> index;
  for (size_t i = 0; i < list.size(); ++i) {
    const JsonView e = list.at(i);
    e.expect_object();
    for (const auto& [key, value] : e.json().items())
      if (key != "name" && key != "base" && key != "description" && key != "gates" &&
          key != "params" && key != "chosen")
        e.at(key).fail("unknown field (name, base, description, gates, params, chosen)");
    MethodDefinition d;
    d.name = e.at("name").as_string();
    if (d.name.empty()) e.at("name").fail("empty method name");
    if (index.count(d.name)) e.at("name").fail("method '" + d.name + "' defined twice");
    d.description = e.at("description").as_string();
    if (d.description.empty()) e.at("description").fail("empty description");
    if (e.has("base")) {
      d.base = e.at("base").as_string();
      if (!index.count(d.base))
        e.at("base").fail("'" + d.name + "' extends '" + d.base + "', not defined before it");
    }
    if (e.has("gates")) d.gates = parse_gates(e.at("gates"));
    if (e.has("params")) {
      d.params = e.at("params").json();
      // Checked here, so a bad key fails when the registry loads, not when it is run.
      RegistrationParams probe;
      set_registration_params(probe, e.at("params"));
    }
    if (e.has("chosen")) {
      const JsonView chosen = e.at("chosen");
      chosen.expect_object();
      for (const auto& [key, value] : chosen.json().items()) {
        const std::string why = chosen.at(key).as_string();
        if (!has_key(d.params, key)) chosen.at(key).fail("'" + key + "' is not among params");
        if (why.empty()) chosen.at(key).fail("empty note");
        d.chosen[key] = why;
      }
    }
    std::vector<std::string> tuned;
    numeric_keys(d.params, "", tuned);
    for (const std::string& key : tuned)
      if (!d.chosen.count(key))
        e.at("params").fail("tuned value '" + key + "' of '" + d.name +
                            "' has no note under \"chosen\" saying how it was chosen");
    index[d.name] = defs.size();
    defs.push_back(std::move(d));
  }
  return defs;
}

const std::vector<MethodDefinition>& method_definitions() {
  static const std::vector<MethodDefinition> list =
      parse_method_definitions(parse_json_text(kMethodsJson, kMethodsFile), kMethodsFile);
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
  if (m.params.observation.crop_facing && !tuned.facing_network)
    throw InputError("command line", "--method",
                     name +
                         " needs the facing network (scripts/train_facing.py; the registration "
                         "parameters name it under \"facing\")");
  if (m.appearance == AppearanceMode::kLearnedMetric && tuned.reid_metric.empty())
    throw InputError("command line", "--method",
                     name +
                         " needs the learned re-id metric (csrd tune --reid writes it into the "
                         "registration parameters)");
  return m;
}

}  // namespace csrd
