# csrd_speed: speed benchmarks of every stage (scene sampling, rendering, detection
# model, pipeline modules, evaluation) on the same frames. Built with the normal build
# so it cannot rot; its benchmarks never run in ctest (scripts/speed.sh runs them), only the
# check that README.md's speed tables are the committed run's (benchmarks/results/).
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

add_test(NAME speed_tables_current
         COMMAND csrd_speed --check ${CMAKE_SOURCE_DIR}/README.md)
# A block without its end marker is refused, naming the document.
add_test(NAME speed_tables_unterminated_refused
         COMMAND csrd_speed --check ${CMAKE_SOURCE_DIR}/benchmarks/testdata/speed_table_unterminated.md)
set_tests_properties(speed_tables_unterminated_refused PROPERTIES
  PASS_REGULAR_EXPRESSION "speed_table_unterminated.md.*no '<!-- end csrd_speed -->'")
