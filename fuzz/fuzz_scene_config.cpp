// A user scene file: JSON text -> merged over the defaults, validated, typed.
#include "core/json_io.h"
#include "fuzz/fuzz_target.h"
#include "generator/scene_config.h"

void fuzz_one(const std::string& text) {
  csrd::config_from_json(csrd::parse_json_text(text, "scene.json"), "scene.json");
}
