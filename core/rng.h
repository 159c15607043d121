// Deterministic random numbers that do not depend on the standard library's
// implementation-defined distributions: the same (seed, stream) gives the same
// numbers on every platform and build.
#pragma once

#include <cstdint>
#include <initializer_list>

namespace csrd {

// Mixes any number of 64-bit keys into one (SplitMix64 finaliser chain).
uint64_t hash_keys(std::initializer_list<uint64_t> keys);

// xoshiro256** generator.
class Rng {
 public:
  explicit Rng(uint64_t seed);
  // A stream derived from keys, e.g. Rng::stream({seed, kFrameStream, frame}).
  static Rng stream(std::initializer_list<uint64_t> keys) { return Rng(hash_keys(keys)); }

  uint64_t next_u64();
  double uniform();                      // [0, 1)
  double uniform(double lo, double hi);  // [lo, hi)
  int uniform_int(int lo, int hi);       // inclusive bounds
  double normal(double mean = 0.0, double stddev = 1.0);
  bool bernoulli(double p) { return uniform() < p; }

 private:
  uint64_t s_[4];
};

// Named stream tags so different uses of one seed never share numbers.
enum StreamTag : uint64_t {
  kFrameStream = 0x4652414d45ull,
  kLayoutStream = 0x4c41594f5554ull,
  kIdentityStream = 0x4944454e54ull,
  kRenderStream = 0x52454e444552ull,
  kDetectStream = 0x444554454354ull,
  kDetectBoxStream = 0x444554424f58ull,  // detector box noise, apart so joints do not move
  kRigStream = 0x524947ull,              // static cameras: one rig per (layout, split)
};

}  // namespace csrd
