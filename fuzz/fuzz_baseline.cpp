// A regression baseline (baselines/*.json, `csrd regress --baseline FILE`).
#include "fuzz/fuzz_target.h"
#include "suite/regression.h"

void fuzz_one(const std::string& text) {
  csrd::baseline_from_json(csrd::parse_json_text(text, "baseline.json"), "baseline.json");
}
