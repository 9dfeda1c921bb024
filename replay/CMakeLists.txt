# col_replay: expert and agent buffers, selectors, rate limiter, the ReplayTable
# and its checkpoints. In-process only; the DDS service (col-replay serve) wraps it.
file(GLOB COL_REPLAY_SRCS CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/selectors/*.cc)
add_library(col_replay STATIC ${COL_REPLAY_SRCS})
target_link_libraries(col_replay PUBLIC col_base col_proto)
col_warnings(col_replay)

add_subdirectory(tools)
