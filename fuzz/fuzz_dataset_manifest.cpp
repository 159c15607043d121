// A dataset manifest (dataset.json).
#include "core/dataset_manifest.h"
#include "fuzz/fuzz_target.h"

void fuzz_one(const std::string& text) {
  csrd::dataset_manifest_from_json(csrd::parse_json_text(text, "dataset.json"), "dataset.json");
}
