// A LocoNet weight file (assets/models/loconet_*.bin, `csrd register --loconet FILE`):
// magic line, JSON header, float32 tensors.
#include "fuzz/fuzz_target.h"
#include "pipeline/loconet.h"

void fuzz_one(const std::string& text) { csrd::LocoNet::from_bytes(text, "loconet.bin"); }
