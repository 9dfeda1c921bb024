# col-replay: the replay process (bench now; the DDS `serve` mode joins here).
add_executable(col-replay col_replay_main.cc bench.cc)
target_link_libraries(col-replay PRIVATE col_replay CLI11::CLI11)
col_warnings(col-replay)
