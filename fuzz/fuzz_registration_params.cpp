// Tuned registration parameters with the re-id metric (assets/models/registration_*.json,
// `csrd register --params FILE`).
#include "fuzz/fuzz_target.h"
#include "pipeline/pipeline.h"

void fuzz_one(const std::string& text) {
  csrd::tuned_params_from_json(csrd::parse_json_text(text, "params.json"), "params.json",
                               /*load_network=*/false);
}
