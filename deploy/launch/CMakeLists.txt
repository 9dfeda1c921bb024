# col-launch: starts a whole topology on this machine.
if(NOT TARGET col_dds OR NOT TARGET col_train_lib)
  return()
endif()
# The supervisor and the Discovery Server helpers, also linked by tests/deploy.
add_library(col_launch_lib STATIC supervisor.cc discovery_server.cc)
target_link_libraries(col_launch_lib PUBLIC col_base)
col_warnings(col_launch_lib)
# The topology builder: TrainConfig + launch options -> the children's command lines.
add_library(col_launch_topology STATIC topology.cc)
target_link_libraries(col_launch_topology PUBLIC col_launch_lib col_train_lib)
col_warnings(col_launch_topology)
add_executable(col-launch col_launch_main.cc ${COL_ASAN_OPTIONS_SRC})
target_link_libraries(col-launch PRIVATE col_launch_topology col_launch_lib col_train_lib col_dds
                                         CLI11::CLI11)
target_compile_definitions(col-launch PRIVATE COL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
col_warnings(col-launch)
