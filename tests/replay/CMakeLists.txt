file(GLOB COL_REPLAY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
col_test(replay_test SOURCES ${COL_REPLAY_TESTS} LIBS col_replay)
col_bench(replay_bench SOURCES replay_bench.cc LIBS col_replay)
