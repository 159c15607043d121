# The bundled registration pipeline (pipeline/README.md): LocoNet, appearance, the re-id
# network (OpenCV DNN), SAM, registration. Reads only images and detections; never
# includes generator/ headers.
file(GLOB csrd_pipeline_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(csrd_pipeline STATIC ${csrd_pipeline_sources})
target_include_directories(csrd_pipeline PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(csrd_pipeline PUBLIC csrd_core PRIVATE ${OpenCV_LIBS} TBB::tbb)

# The method registry (pipeline/methods.json) is compiled in: the binary needs no file to
# list or run its methods, and editing the file re-runs CMake.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/methods.json)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/methods.json CSRD_METHODS_JSON)
configure_file(methods_json.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/methods_json.cpp @ONLY)
target_sources(csrd_pipeline PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/methods_json.cpp)
