// Shared by the fuzz targets, each of which defines fuzz_one(): run a parser on the input.
// An InputError is the expected outcome for bad input; anything else (another exception,
// a crash, a sanitizer report) is a bug, and libFuzzer reports an escaping exception as
// a crash (deadly signal from std::terminate).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.h"

void fuzz_one(const std::string& text);

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    fuzz_one(std::string(reinterpret_cast<const char*>(data), size));
  } catch (const csrd::InputError&) {
  }
  return 0;
}
