// A rigged human, .gltf (JSON) or .glb bytes, through tinygltf and the csrd loader.
// External buffer URIs resolve against a folder that does not exist.
#include "assets/human_model.h"
#include "fuzz/fuzz_target.h"

void fuzz_one(const std::string& text) {
  csrd::HumanModel::load_gltf_bytes(text, "human.gltf", "/nonexistent-csrd-fuzz");
}
