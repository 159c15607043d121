# libFuzzer targets, one per parser of user files (docs/testing.md). Configured instead of
# the product when -DCSRD_FUZZ=ON, with clang: only the libraries the parsers need are
# built, instrumented for coverage and with AddressSanitizer + UndefinedBehaviorSanitizer.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CSRD_FUZZ needs clang (CXX=clang++): libFuzzer is part of clang")
endif()
set(csrd_fuzz_sanitizers "-fsanitize=address,undefined" "-fno-sanitize-recover=undefined")
add_compile_options(-fsanitize=fuzzer-no-link ${csrd_fuzz_sanitizers} -fno-omit-frame-pointer -g)
add_link_options(${csrd_fuzz_sanitizers})

add_subdirectory(${CMAKE_SOURCE_DIR}/core ${CMAKE_BINARY_DIR}/core)
add_subdirectory(${CMAKE_SOURCE_DIR}/assets ${CMAKE_BINARY_DIR}/assets)
add_subdirectory(${CMAKE_SOURCE_DIR}/eval ${CMAKE_BINARY_DIR}/eval)
# The generator's parsers without the renderer (Embree, OpenImageIO), which they do not use.
add_library(csrd_generator_parsers STATIC
  ${CMAKE_SOURCE_DIR}/generator/scene_config.cpp
  ${CMAKE_SOURCE_DIR}/generator/detections_import.cpp
  ${CMAKE_SOURCE_DIR}/generator/detector_model.cpp)
target_link_libraries(csrd_generator_parsers PUBLIC csrd_core)

set(csrd_fuzz_targets)
foreach(name scene_config gltf_human detections detection_ids predictions frame_annotation
        dataset_manifest leaderboard detections_import)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE csrd_core csrd_assets csrd_eval csrd_generator_parsers)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(fuzz_${name} PRIVATE CSRD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  list(APPEND csrd_fuzz_targets fuzz_${name})
endforeach()
add_custom_target(fuzz_all DEPENDS ${csrd_fuzz_targets})
