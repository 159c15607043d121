add_library(csrd_generator
  city_layout.cpp
  city_meshes.cpp
  embree_scene.cpp
  image_io.cpp
  mesh_builder.cpp
  renderer.cpp
  scene_config.cpp
  shading.cpp
  visible_boxes.cpp
)
target_link_libraries(csrd_generator
  PUBLIC csrd_core embree
  PRIVATE TBB::tbb OpenImageIO::OpenImageIO)

# Renderer benchmark (Google Benchmark); built when the library is there, never run by ctest.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(render_bench bench/render_bench.cpp)
  target_link_libraries(render_bench PRIVATE csrd_generator TBB::tbb benchmark::benchmark)
endif()
