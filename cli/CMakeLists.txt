# The csrd binary: a thin front end; every command group is one *_commands.cpp file
# that registers itself, so adding a command group touches no other file.
file(GLOB csrd_command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_commands.cpp)
if(NOT TARGET csrd_eval)
  list(FILTER csrd_command_sources EXCLUDE REGEX "(eval|bench)_commands\\.cpp$")
endif()
add_executable(csrd main.cpp command_registry.cpp ${csrd_command_sources})
target_link_libraries(csrd PRIVATE csrd_core CLI11::CLI11 TBB::tbb)
foreach(lib generator eval pipeline)
  if(TARGET csrd_${lib})
    target_link_libraries(csrd PRIVATE csrd_${lib})
  endif()
endforeach()
set_target_properties(csrd PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
