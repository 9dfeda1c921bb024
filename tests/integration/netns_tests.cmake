# The multi-host tests on network namespaces (deploy/netns). Included from
# tests/integration/CMakeLists.txt.

# netns_monitor prints what reaches a namespace over DDS (stats, chunks per actor).
if(TARGET col_dds)
  add_executable(netns_monitor ${CMAKE_CURRENT_SOURCE_DIR}/netns_monitor.cc ${COL_ASAN_OPTIONS_SRC})
  target_link_libraries(netns_monitor PRIVATE col_dds col_proto col_base CLI11::CLI11)
  col_warnings(netns_monitor)
endif()

# nfq_delay holds an NFQUEUE's packets for a fixed delay (this kernel has no sch_netem).
add_executable(nfq_delay ${CMAKE_CURRENT_SOURCE_DIR}/nfq_delay.cc ${COL_ASAN_OPTIONS_SRC})
col_warnings(nfq_delay)

# Under ASan+UBSan (COL_SANITIZE) the processes are slower: COL_SANITIZED=1 gives
# the script's own deadline more time, and ctest's timeout stays above it.
set(netns_timeout 240)
set(netns_env "COL_SOURCE_DIR=${CMAKE_SOURCE_DIR};COL_BINARY_DIR=${CMAKE_BINARY_DIR}")
if(COL_SANITIZE)
  set(netns_timeout 480)
  list(APPEND netns_env "COL_SANITIZED=1")
endif()
# Registered unconditionally: without root, the col binaries or netns_monitor it
# fails with the reason (it never skips).
foreach(mode lan ds)
  add_test(NAME netns_${mode}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns_test.sh --mode ${mode}
                   --bin-dir ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties(netns_${mode} PROPERTIES
    TIMEOUT ${netns_timeout}
    # Both modes use root-only network namespaces and keep the 2 cores busy.
    RUN_SERIAL TRUE
    LABELS "integration;netns"
    ENVIRONMENT "${netns_env}")
endforeach()

# col-launch --discovery-server in a loopback-only namespace of its own: the run
# trains through the server it starts, and nothing outlives col-launch.
add_test(NAME launch_discovery_server
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/launch_ds_test.sh --bin-dir ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(launch_discovery_server PROPERTIES
  TIMEOUT 420
  RUN_SERIAL TRUE
  LABELS "integration;netns"
  ENVIRONMENT "${netns_env}")

# docs/deploy.md's two-host guide, its marked code blocks run as written on two
# namespaces joined by a veth pair: with the Discovery Server (4a) and multicast (4b).
foreach(mode ds lan)
  add_test(NAME two_hosts_guide_${mode}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/two_hosts_test.sh --mode ${mode}
                   --bin-dir ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties(two_hosts_guide_${mode} PROPERTIES
    TIMEOUT 420
    RUN_SERIAL TRUE
    LABELS "integration;netns"
    ENVIRONMENT "${netns_env}")
endforeach()

# Network faults on an actor host: 10 % loss and 50 ms delay both ways, a 30 s partition that
# heals, and every transition the actors sent in the replay's final checkpoint
# exactly once (tests/integration/netns_faults_test.sh).
add_test(NAME netns_faults
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns_faults_test.sh --bin-dir ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(netns_faults PROPERTIES
  TIMEOUT ${netns_timeout}
  RUN_SERIAL TRUE
  LABELS "integration;netns"
  ENVIRONMENT "${netns_env}")
