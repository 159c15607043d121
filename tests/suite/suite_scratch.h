// Shared fixture of the suite tests: one scratch folder per test process (CTest runs
// each test in its own process, in parallel), removed when the process's tests end.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace csrd::testing {

inline const std::filesystem::path& suite_scratch() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d =
        std::filesystem::temp_directory_path() / ("csrd_suite_tests_" + std::to_string(::getpid()));
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

class RemoveSuiteScratch : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(suite_scratch(), ec);
  }
};
// One registration per test binary (an inline variable has one instance).
[[maybe_unused]] inline ::testing::Environment* const kRemoveSuiteScratch =
    ::testing::AddGlobalTestEnvironment(new RemoveSuiteScratch);

}  // namespace csrd::testing
