add_library(csrd_generator
  annotate.cpp
  city_layout.cpp
  city_meshes.cpp
  dataset_writer.cpp
  detections_import.cpp
  detector_model.cpp
  embree_scene.cpp
  export_coco.cpp
  export_csrd.cpp
  export_wildtrack.cpp
  exporter.cpp
  frame_builder.cpp
  image_io.cpp
  mesh_builder.cpp
  renderer.cpp
  scene_config.cpp
  shading.cpp
  triangle_hit.cpp
  visible_boxes.cpp
)
target_link_libraries(csrd_generator
  PUBLIC csrd_core csrd_assets embree
  PRIVATE TBB::tbb OpenImageIO::OpenImageIO)
# export_wildtrack writes OpenCV FileStorage XML; PUBLIC so tests can read it back.
target_link_libraries(csrd_generator PUBLIC ${OpenCV_LIBS})

set_source_files_properties(renderer.cpp shading.cpp triangle_hit.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
