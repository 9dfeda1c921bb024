# col-launch: starts a whole topology on this machine.
if(NOT TARGET col_dds OR NOT TARGET col_train_lib)
  return()
endif()
add_executable(col-launch col_launch_main.cc discovery_server.cc supervisor.cc ${COL_ASAN_OPTIONS_SRC})
target_link_libraries(col-launch PRIVATE col_train_lib col_dds CLI11::CLI11)
target_compile_definitions(col-launch PRIVATE COL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
col_warnings(col-launch)
