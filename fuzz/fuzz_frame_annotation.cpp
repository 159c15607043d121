// A frame annotation (frames/<frame>.json).
#include "core/annotation.h"
#include "fuzz/fuzz_target.h"

void fuzz_one(const std::string& text) {
  csrd::frame_annotation_from_json(csrd::parse_json_text(text, "f.json"), "f.json");
}
