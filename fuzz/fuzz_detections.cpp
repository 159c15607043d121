// A detections .jsonl file: one frame object per line (as read_detections reads it).
#include "core/detections.h"
#include "fuzz/fuzz_target.h"

void fuzz_one(const std::string& text) {
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(start, end - start);
    if (line.find_first_not_of(" \t\r") != std::string::npos)
      csrd::frame_detections_from_json(csrd::parse_json_text(line, "d.jsonl"), "d.jsonl");
    start = end + 1;
  }
}
