// `csrd detect --from FILE` (OpenPifPaf-style predictions per image), matched against
// the frame annotation of the bad-input corpus (frame 0, views 1 and 2).
#include "core/annotation.h"
#include "fuzz/fuzz_target.h"
#include "generator/detections_import.h"

namespace {
const std::vector<csrd::FrameAnnotation>& frames() {
  static const std::vector<csrd::FrameAnnotation> f = {csrd::read_frame_annotation(
      std::string(CSRD_SOURCE_DIR) + "/tests/bad_inputs/valid/frame_annotation.json")};
  return f;
}
}  // namespace

void fuzz_one(const std::string& text) {
  // "file" entries name other files; keep the harness away from devices (a read of
  // /dev/stdin would block) - reading files is not what is fuzzed here.
  if (text.find("/dev") != std::string::npos || text.find("/proc") != std::string::npos) return;
  csrd::import_detections_json(csrd::parse_json_text(text, "from.json"), "from.json",
                               "/nonexistent-csrd-fuzz", frames());
}
