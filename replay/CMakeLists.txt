# col_replay: expert and agent buffers, selectors, rate limiter, the ReplayTable
# and its checkpoints. In-process only: no Fast DDS.
file(GLOB COL_REPLAY_SRCS CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/selectors/*.cc)
add_library(col_replay STATIC ${COL_REPLAY_SRCS})
target_link_libraries(col_replay PUBLIC col_base col_proto col_core col_files)
col_warnings(col_replay)

# col_replay_service: the ReplayTable served over DDS (the body of col-replay serve).
add_library(col_replay_service STATIC service/replay_service.cc)
target_link_libraries(col_replay_service PUBLIC col_replay col_dds col_envsim)
col_warnings(col_replay_service)

# col_replay_client: the in-process ReplayClient (idl/core/replay_client.h) over a
# ReplayTable; the DDS one is idl/dds/dds_replay_client.h.
add_library(col_replay_client STATIC client/local_replay_client.cc)
target_link_libraries(col_replay_client PUBLIC col_replay)
col_warnings(col_replay_client)

add_subdirectory(tools)
