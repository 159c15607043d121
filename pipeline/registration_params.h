// The registration parameters by name: what a method definition (pipeline/methods.json)
// may set. Each entry knows its member, type and range, so a misspelt key or an
// out-of-range value is an error naming the file, the method and the key.
#pragma once

#include <string>
#include <vector>

#include "core/json_io.h"
#include "pipeline/registration.h"

namespace csrd {

// Sets every key of the object `overrides` ({"consensus_radius_m": 2.5, "ray_noise":
// {"enabled": true}, ...}); enums by name ("rigid_consensus"). InputError otherwise.
void set_registration_params(RegistrationParams& params, const JsonView& overrides);

// Every settable key ("ray_noise/floor_m" for nested ones), in declaration order.
std::vector<std::string> registration_param_keys();

}  // namespace csrd
