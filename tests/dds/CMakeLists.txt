col_test(dds_wire_test SOURCES wire_test.cc LIBS col_dds col_proto fastrtps)

# The service toolkit's rules without a DDS domain: control matching, stats period.
col_test(dds_service_toolkit_test SOURCES service_toolkit_test.cc LIBS col_dds)

# Which weight snapshots an actor takes (WeightsGate), without a DDS domain.
col_test(dds_weights_gate_test SOURCES weights_gate_test.cc LIBS col_dds_clients)

# The other process of the transport tests.
add_executable(dds_peer dds_peer.cc ${COL_ASAN_OPTIONS_SRC})
target_link_libraries(dds_peer PRIVATE col_dds CLI11::CLI11)
col_warnings(dds_peer)

col_test(dds_transport_test SOURCES transport_test.cc ${COL_ASAN_OPTIONS_SRC} LIBS col_dds)
target_compile_definitions(dds_transport_test PRIVATE COL_DDS_PEER_PATH="$<TARGET_FILE:dds_peer>")
add_dependencies(dds_transport_test dds_peer)

# col-dds-bench: transport throughput and latency between two processes (not a
# test; see docs/performance.md, Transport).
add_executable(col-dds-bench dds_bench.cc ${COL_ASAN_OPTIONS_SRC})
target_link_libraries(col-dds-bench PRIVATE col_dds CLI11::CLI11)
col_warnings(col-dds-bench)

# DdsReplayClient on a real (loopback) domain: a reopened insert writer delivers.
col_test(dds_replay_client_test SOURCES replay_client_test.cc ${COL_ASAN_OPTIONS_SRC} LIBS col_dds_clients)
