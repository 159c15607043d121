#include "core/cpu_features.h"

namespace csrd {

std::string cpu_features() {
#if defined(__x86_64__) || defined(__i386__)
#if defined(__x86_64__)
  const std::string arch = "x86-64";
#else
  const std::string arch = "x86";
#endif
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512cd") &&
      __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512bw") &&
      __builtin_cpu_supports("avx512vl"))
    return arch + " avx512";
  if (__builtin_cpu_supports("avx2")) return arch + " avx2";
  if (__builtin_cpu_supports("avx")) return arch + " avx";
  if (__builtin_cpu_supports("sse4.2")) return arch + " sse4.2";
  return arch + " sse2";
#elif defined(__aarch64__)
  return "aarch64";
#else
  return "unknown";
#endif
}

}  // namespace csrd
