# col-replay: the replay process (serve over DDS, bench, bench-ingest, inspect).
add_executable(col-replay col_replay_main.cc bench.cc ingest_bench.cc inspect.cc ${COL_ASAN_OPTIONS_SRC})
target_link_libraries(col-replay PRIVATE col_replay_service CLI11::CLI11)
col_warnings(col-replay)
