# csrd_assets: rigged glTF humans (loading, posing, COCO joints) and identity appearance.
add_library(csrd_assets
  appearance.cpp
  body_part.cpp
  coco_joint_map.cpp
  gait.cpp
  human_model.cpp
  mixamo_skeleton.cpp
  posed_human.cpp
)
target_include_directories(csrd_assets PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(csrd_assets PUBLIC csrd_core PRIVATE TinyGLTF::TinyGLTF)

# The asset maker: writes assets/humans/*.gltf. Built, never run by the build.
add_executable(csrd_make_humans tools/make_humans.cpp mixamo_skeleton.cpp)
target_include_directories(csrd_make_humans PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(csrd_make_humans PRIVATE Eigen3::Eigen TinyGLTF::TinyGLTF)
target_compile_definitions(csrd_make_humans PRIVATE CSRD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# Debug views of posed humans (front, side, back, walking) as PNG.
add_executable(csrd_render_humans tools/render_humans.cpp)
target_link_libraries(csrd_render_humans PRIVATE csrd_assets opencv_core opencv_imgproc
  opencv_imgcodecs)
