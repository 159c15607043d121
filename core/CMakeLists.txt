add_library(csrd_core
  annotation.cpp
  assignment.cpp
  atomic_file.cpp
  camera.cpp
  coco.cpp
  dataset_manifest.cpp
  dataset_merge.cpp
  dataset_progress.cpp
  dataset_verify.cpp
  detections.cpp predictions.cpp
  error.cpp
  geometry.cpp
  json_io.cpp
  rng.cpp
  triangle_mesh.cpp
  sha256.cpp
)
target_include_directories(csrd_core PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(csrd_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE OpenSSL::Crypto)
target_compile_definitions(csrd_core PUBLIC CSRD_VERSION="${PROJECT_VERSION}"
  CSRD_DEFAULT_DATA_DIR="${CSRD_DATA_DIR}")
