# csrd_suite: `csrd bench` and `csrd regress` — the one library that sees the generator,
# the pipeline and the metrics together (both of those stay unaware of each other).
add_library(csrd_suite
  bench.cpp
  bench_report.cpp
  detect_dataset.cpp
  detector_calibration.cpp
  fingerprints.cpp
  regression.cpp
  report_scripts.cpp
  tolerance_rule.cpp
)
target_link_libraries(csrd_suite
  PUBLIC csrd_core csrd_eval
  PRIVATE csrd_generator csrd_detectors csrd_pipeline OpenSSL::Crypto ${OpenCV_LIBS})

# report.html's page (HTML, CSS, the report's own script) compiled in as a raw string, so
# the binary needs no data file to write it. Re-generated when the page changes.
set(csrd_report_page ${CMAKE_CURRENT_SOURCE_DIR}/report/report_page.html)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${csrd_report_page})
file(READ ${csrd_report_page} csrd_report_page_text)
string(FIND "${csrd_report_page_text}" ")csrd_report_page\"" csrd_report_delimiter)
if(NOT csrd_report_delimiter EQUAL -1)
  message(FATAL_ERROR "${csrd_report_page} contains the raw-string delimiter")
endif()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/report_template.h.tmp
  "// Generated from suite/report/report_page.html by suite/CMakeLists.txt.\n#pragma once\n"
  "namespace csrd {\ninline constexpr const char* kReportTemplate = R\"csrd_report_page("
  "${csrd_report_page_text})csrd_report_page\";\n}  // namespace csrd\n")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/report_template.h.tmp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/suite/report_template.h COPYONLY)
target_include_directories(csrd_suite PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
