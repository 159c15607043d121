# The bundled registration pipeline (pipeline/README.md): LocoNet, appearance, the re-id
# network (OpenCV DNN), SAM, registration. Reads only images and detections; never
# includes generator/ headers.
file(GLOB csrd_pipeline_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(csrd_pipeline STATIC ${csrd_pipeline_sources})
target_include_directories(csrd_pipeline PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(csrd_pipeline PUBLIC csrd_core PRIVATE ${OpenCV_LIBS} TBB::tbb)
