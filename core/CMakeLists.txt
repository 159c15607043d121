add_library(csrd_core
  annotation.cpp
  assignment.cpp
  association_scoring.cpp
  atomic_file.cpp
  cache_dir.cpp
  camera.cpp
  coco.cpp
  coco_rle.cpp
  cpu_features.cpp
  dataset_files.cpp
  dataset_manifest.cpp
  dataset_merge.cpp
  dataset_progress.cpp
  dataset_verify.cpp
  detections.cpp predictions.cpp
  error.cpp
  generated_blocks.cpp
  geometry.cpp
  json_io.cpp
  output_paths.cpp
  person_view_context.cpp
  rng.cpp
  safe_name.cpp
  split.cpp
  triangle_mesh.cpp
  sha256.cpp
)
target_include_directories(csrd_core PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(csrd_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE OpenSSL::Crypto)
target_compile_definitions(csrd_core PUBLIC CSRD_VERSION="${PROJECT_VERSION}"
  CSRD_DEFAULT_DATA_DIR="${CSRD_DATA_DIR}")

# portable_math.cpp replaces libm's CPU-dispatched functions (see the file). It is an
# object every binary using csrd_core links directly, not an archive member the linker
# may skip, so its definitions always win over libm's.
find_library(SLEEF_LIBRARY sleef REQUIRED)
find_path(SLEEF_INCLUDE_DIR sleef.h REQUIRED)
add_library(csrd_portable_math OBJECT portable_math.cpp)
target_include_directories(csrd_portable_math PRIVATE ${SLEEF_INCLUDE_DIR})
target_sources(csrd_core INTERFACE $<TARGET_OBJECTS:csrd_portable_math>)
target_link_libraries(csrd_core PUBLIC ${SLEEF_LIBRARY})
