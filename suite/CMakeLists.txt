# csrd_suite: `csrd bench` and `csrd regress` — the one library that sees the generator,
# the pipeline and the metrics together (both of those stay unaware of each other).
add_library(csrd_suite
  bench.cpp
  bench_report.cpp
  fingerprints.cpp
  regression.cpp
  tolerance_rule.cpp
)
target_link_libraries(csrd_suite
  PUBLIC csrd_core csrd_eval
  PRIVATE csrd_generator csrd_detectors csrd_pipeline OpenSSL::Crypto)
