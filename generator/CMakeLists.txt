add_library(csrd_generator
  city_layout.cpp
  city_meshes.cpp
  embree_scene.cpp
  mesh_builder.cpp
  scene_config.cpp
)
target_link_libraries(csrd_generator
  PUBLIC csrd_core embree
  PRIVATE TBB::tbb)
