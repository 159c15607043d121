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
add_subdirectory(${CMAKE_SOURCE_DIR}/pipeline ${CMAKE_BINARY_DIR}/pipeline)
# The baseline reader lives in the bench suite, which links every module.
add_subdirectory(${CMAKE_SOURCE_DIR}/generator ${CMAKE_BINARY_DIR}/generator)
add_subdirectory(${CMAKE_SOURCE_DIR}/detectors ${CMAKE_BINARY_DIR}/detectors)
add_subdirectory(${CMAKE_SOURCE_DIR}/suite ${CMAKE_BINARY_DIR}/suite)
# target:library pairs; each target links only what its parser needs.
set(csrd_fuzz_targets)
foreach(pair scene_config:csrd_generator gltf_human:csrd_assets detections:csrd_core
        detection_ids:csrd_core predictions:csrd_core frame_annotation:csrd_core
        dataset_manifest:csrd_core leaderboard:csrd_eval
        detections_import:csrd_generator registration_params:csrd_pipeline
        loconet:csrd_pipeline baseline:csrd_suite)
  string(REPLACE ":" ";" pair "${pair}")
  list(GET pair 0 name)
  list(GET pair 1 lib)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${lib})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(fuzz_${name} PRIVATE CSRD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  list(APPEND csrd_fuzz_targets fuzz_${name})
endforeach()
add_custom_target(fuzz_all DEPENDS ${csrd_fuzz_targets})
