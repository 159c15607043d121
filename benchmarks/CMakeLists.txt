# csrd_speed: speed benchmarks of every stage (scene sampling, rendering, detection
# model, pipeline modules, evaluation) on the same frames. Built with the normal build
# so it cannot rot; never run by ctest (scripts/speed.sh runs it).
add_executable(csrd_speed
  speed_main.cpp
  speed_data.cpp
  speed_table.cpp
  generator_bench.cpp
  pipeline_bench.cpp
  eval_bench.cpp
)
target_include_directories(csrd_speed PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(csrd_speed PRIVATE
  csrd_generator csrd_pipeline csrd_eval TBB::tbb benchmark::benchmark
  opencv_core opencv_imgproc opencv_quality)
