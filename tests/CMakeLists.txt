# One test binary per module; each file under tests/<module>/ is part of it.
function(csrd_add_test_binary name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE CSRD_TEST_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

file(GLOB core_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
csrd_add_test_binary(core_tests SOURCES ${core_test_sources} LIBS csrd_core)

foreach(module assets generator detectors eval pipeline suite)
  file(GLOB module_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  if(module_sources AND TARGET csrd_${module})
    csrd_add_test_binary(${module}_tests SOURCES ${module_sources} LIBS csrd_${module})
  endif()
endforeach()

# The real detector's tests generate a small dataset with images.
if(TARGET detectors_tests)
  target_link_libraries(detectors_tests PRIVATE csrd_generator)
endif()

# The regression tolerance tests rebuild predictions from the pipeline's own outputs.
if(TARGET suite_tests)
  target_link_libraries(suite_tests PRIVATE csrd_pipeline)
endif()

# The bad-input corpus (tests/bad_inputs/<kind>/, expectations in expected.json) runs
# through the library parsers and, for a few cases, through the csrd binary.
if(TARGET csrd_suite)
  csrd_add_test_binary(bad_inputs_tests SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs/bad_inputs_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs/output_paths_cli_test.cpp
    LIBS csrd_generator csrd_eval csrd_pipeline csrd_suite)
  target_compile_definitions(bad_inputs_tests PRIVATE
    CSRD_BAD_INPUTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs" CSRD_BINARY="$<TARGET_FILE:csrd>")
  add_dependencies(bad_inputs_tests csrd)
endif()

# report.html in a real browser (headless Chromium; scripts/test.sh installs it): registered
# when Chromium is found, since nothing else here can run the page's script.
find_program(CSRD_CHROMIUM NAMES chromium chromium-browser google-chrome)
if(CSRD_CHROMIUM AND TARGET csrd)
  add_test(NAME ReportInBrowser.ChartsDrawAndTheFallbackKeepsTables
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/suite/report_in_browser.sh $<TARGET_FILE:csrd>
            ${CSRD_CHROMIUM} ${CMAKE_CURRENT_BINARY_DIR}/report_in_browser)
  set_tests_properties(ReportInBrowser.ChartsDrawAndTheFallbackKeepsTables PROPERTIES TIMEOUT 600)
else()
  message(STATUS "Chromium not found: the report's browser test is not registered (scripts/test.sh installs it)")
endif()

# Training the re-id network (scripts/train_reid.py with Debian's python3-torch; scripts/
# test.sh installs it via scripts/setup_reid.sh): registered when a Python with torch, numpy
# and OpenCV is found.
find_program(CSRD_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(CSRD_PYTHON3 AND TARGET csrd)
  execute_process(COMMAND ${CSRD_PYTHON3} -c "import torch, numpy, cv2"
                  RESULT_VARIABLE csrd_torch_missing OUTPUT_QUIET ERROR_QUIET)
endif()
if(CSRD_PYTHON3 AND TARGET csrd AND NOT csrd_torch_missing)
  add_test(NAME TrainReid.QuickTrainingIsReproducibleAndRunsInCsrd
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/train_reid_quick.sh $<TARGET_FILE:csrd>
            ${CSRD_PYTHON3} ${CMAKE_SOURCE_DIR}/scripts/train_reid.py
            ${CMAKE_CURRENT_BINARY_DIR}/train_reid_quick)
  set_tests_properties(TrainReid.QuickTrainingIsReproducibleAndRunsInCsrd PROPERTIES TIMEOUT 900)
else()
  message(STATUS "python3 with torch, numpy and cv2 not found: the re-id training test is not registered (scripts/setup_reid.sh installs them)")
endif()

# The generator tests also run the csrd binary (a real kill -9 during generation).
if(TARGET generator_tests AND TARGET csrd)
  target_compile_definitions(generator_tests PRIVATE CSRD_BINARY="$<TARGET_FILE:csrd>")
  add_dependencies(generator_tests csrd)
endif()
