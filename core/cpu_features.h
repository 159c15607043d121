// The CPU's vector instruction level, as a short string ("x86-64 avx512", "x86-64 avx2",
// "aarch64"). Embree picks its kernels by this level, and different kernels may trace
// rays to different bytes, so regression baselines record it beside their fingerprints.
#pragma once

#include <string>

namespace csrd {

// Architecture and the highest level of sse2 < sse4.2 < avx < avx2 < avx512 the CPU
// supports (avx512 = the F, CD, DQ, BW and VL subsets Embree's AVX-512 kernels need).
std::string cpu_features();

}  // namespace csrd
