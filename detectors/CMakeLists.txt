# csrd_detectors: real, pretrained detectors run on a dataset's images (Node worker
# processes, detectors/node/), producing the input of `csrd detect --from`.
add_library(csrd_detectors
  real_detector.cpp
)
target_link_libraries(csrd_detectors
  PUBLIC csrd_core
  PRIVATE csrd_generator)
