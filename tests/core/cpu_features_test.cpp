// The CPU level string regression baselines record: the architecture and one level.
#include <gtest/gtest.h>

#include <set>

#include "core/cpu_features.h"

namespace csrd {
namespace {

TEST(CpuFeatures, ArchitectureAndOneLevel) {
  const std::string s = cpu_features();
  EXPECT_EQ(s, cpu_features());  // stable within a process
#if defined(__x86_64__)
  ASSERT_EQ(s.rfind("x86-64 ", 0), 0u) << s;
  const std::set<std::string> levels = {"sse2", "sse4.2", "avx", "avx2", "avx512"};
  EXPECT_TRUE(levels.count(s.substr(7))) << s;
#else
  EXPECT_FALSE(s.empty());
#endif
}

}  // namespace
}  // namespace csrd
