cmake_minimum_required(VERSION 3.20)
project(csrd VERSION 0.5.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Deterministic floating point: no fused multiply-add contraction, so results do not
# depend on how the compiler schedules an expression.
add_compile_options(-Wall -Wextra -Wno-maybe-uninitialized -ffp-contract=off)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(embree 3 REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs dnn)
find_package(OpenImageIO REQUIRED)
find_package(CLI11 REQUIRED)
find_package(GTest REQUIRED)

# Where the binary finds scenes/ and assets/ unless CSRD_DATA_DIR says otherwise.
set(CSRD_DATA_DIR "${CMAKE_SOURCE_DIR}" CACHE PATH "Folder holding scenes/ and assets/")

# -DCSRD_FUZZ=ON (with clang) builds only the libFuzzer targets of fuzz/ and the
# libraries they need, instrumented; see docs/testing.md and scripts/fuzz.sh.
option(CSRD_FUZZ "Build the libFuzzer targets (fuzz/) instead of the product" OFF)
if(CSRD_FUZZ)
  add_subdirectory(fuzz)
  return()
endif()

enable_testing()
include(GoogleTest)

add_subdirectory(core)
add_subdirectory(assets)
add_subdirectory(generator)
add_subdirectory(detectors)
add_subdirectory(pipeline)
add_subdirectory(eval)
add_subdirectory(suite)
add_subdirectory(cli)
add_subdirectory(tests)
# Speed benchmarks of every stage (Google Benchmark, libbenchmark-dev): built with the
# normal build, never run by ctest (scripts/speed.sh runs them); ctest checks that the
# README's speed tables are the committed run's.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_subdirectory(benchmarks)
endif()
