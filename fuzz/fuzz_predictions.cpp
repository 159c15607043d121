// A submission (predictions .json), including the NaN / Infinity literal diagnosis.
#include "core/predictions.h"
#include "fuzz/fuzz_target.h"

void fuzz_one(const std::string& text) { csrd::parse_predictions_text(text, "predictions.json"); }
