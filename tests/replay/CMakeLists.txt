file(GLOB COL_REPLAY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
list(FILTER COL_REPLAY_TESTS EXCLUDE REGEX "service_integration_test\\.cc$")
col_test(replay_test SOURCES ${COL_REPLAY_TESTS} LIBS col_replay)
col_bench(replay_bench SOURCES replay_bench.cc LIBS col_replay)

# col-replay serve as a real process over DDS (needs the binary built first).
col_test(replay_service_test SOURCES service_integration_test.cc ${COL_ASAN_OPTIONS_SRC} LIBS col_replay col_dds)
add_dependencies(replay_service_test col-replay)
