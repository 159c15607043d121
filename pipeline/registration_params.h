// The registration parameters by name: what a method definition (pipeline/methods.json)
// may set. Each entry knows its member, type and range, so a misspelt key or an
// out-of-range value is an error naming the file, the method and the key.
#pragma once

#include <string>
#include <vector>

#include "core/json_io.h"
#include "pipeline/registration.h"

namespace csrd {

// Sets every key of the object `overrides`, grouped by stage ({"pose": {"estimator":
// "rigid_consensus", "consensus_radius_m": 2.5}, "ray_noise": {"enabled": true}}; enums
// by name), then checks the result (RegistrationParams::check). InputError otherwise.
void set_registration_params(RegistrationParams& params, const JsonView& overrides);

// Every settable key as "<stage>/<member>" ("pose/consensus_radius_m"), in table order.
std::vector<std::string> registration_param_keys();

}  // namespace csrd
