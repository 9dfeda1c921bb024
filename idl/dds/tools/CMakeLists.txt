# col-dds-bench: transport throughput and latency between two processes.
add_executable(col-dds-bench dds_bench.cc)
target_link_libraries(col-dds-bench PRIVATE col_dds CLI11::CLI11)
col_warnings(col-dds-bench)
