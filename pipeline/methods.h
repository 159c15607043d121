// The bundled registration methods as data (pipeline/methods.json, compiled in): one
// entry per method — its name, the method it extends, a description, which tuned gates
// (and so which appearance similarity) it associates with, the registration parameters
// it sets on top of its base's, and how each tuned value was chosen. A method that only
// changes parameters is one entry in methods.json. Behaviour lives in the registration
// stages (pipeline/registration.h), which the parameters switch on; the gates come from
// the parameters file (csrd tune).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "pipeline/pipeline.h"

namespace csrd {

// Which tuned gates a method uses, and so its appearance similarity.
enum class MethodGates {
  kDefault,             // self-supervised histograms when trained, else the untrained ones
  kHistogram,           // the untrained HSV histograms (min_similarity, max_angle_deg)
  kSelfSupervisedHist,  // the self-supervised histograms; an error when untrained
  kLearnedMetric,       // the re-id metric (reid_*)
  kLearnedMetricRigid,  // the re-id metric with csrd-reid's own gates (reid_rigid_*)
  kCnn,                 // the re-id network alone (cnn_*)
  kCnnSelfSupervised,   // the re-id network fine-tuned by self-supervision (cnn_selfsup_*)
  kOracleIds,           // the id sidecar (ground truth)
};

struct MethodDefinition {
  std::string name;
  std::string base;  // the method this one extends; empty: the registration defaults
  std::string description;
  MethodGates gates = MethodGates::kDefault;  // kDefault on a derived method: its base's
  Json params = Json::object();  // registration parameters on top of the base's (by key)
  // How each tuned value of `params` was chosen, by key ("ray_noise/floor_m" when nested).
  std::map<std::string, std::string> chosen;
};

// The definitions of `methods_json` (the "csrd-methods 1" format of pipeline/methods.json);
// InputError naming `file`, the method and the field when an entry is malformed, a base
// is not defined before it, or a tuned number has no "chosen" note.
std::vector<MethodDefinition> parse_method_definitions(const Json& methods_json,
                                                       const std::string& file);

// Every bundled method, in the order help and leaderboards list them.
const std::vector<MethodDefinition>& method_definitions();
const std::vector<std::string>& method_names();

// The definition of `name`; InputError("command line", field) listing the methods otherwise.
const MethodDefinition& find_method(const std::string& name, const std::string& field = "--method");

// The runnable method: the base chain's parameters and gates resolved against `tuned`.
// InputError("command line", "--method", ...) for an unknown name or when `tuned` lacks a
// model the method needs.
MethodSpec method_spec(const std::string& name, const TunedParams& tuned);

}  // namespace csrd
