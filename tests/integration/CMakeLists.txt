# Integration tests: the real col processes over real Fast DDS on loopback.
col_test(topology_test SOURCES topology_test.cc ${COL_ASAN_OPTIONS_SRC} LIBS col_dds col_envsim col_proto)
target_compile_definitions(topology_test PRIVATE
  COL_LAUNCH_BIN="$<TARGET_FILE:col-launch>"
  COL_CONFIG_DIR="${CMAKE_SOURCE_DIR}/deploy/configs")
add_dependencies(topology_test col-launch col-replay col-learner col-actor)
# Defence in depth without security: a rogue participant's shutdown, forged and NaN weights.
col_test(defence_test SOURCES defence_test.cc ${COL_ASAN_OPTIONS_SRC} LIBS col_dds col_envsim col_proto)
target_compile_definitions(defence_test PRIVATE
  COL_LAUNCH_BIN="$<TARGET_FILE:col-launch>"
  COL_CONFIG_DIR="${CMAKE_SOURCE_DIR}/deploy/configs")
add_dependencies(defence_test col-launch col-replay col-learner col-actor)
# DDS Security: a secured col-launch run; strangers and an actor's identity refused.
col_test(security_test SOURCES security_test.cc ${COL_ASAN_OPTIONS_SRC} LIBS col_dds col_envsim col_proto)
target_compile_definitions(security_test PRIVATE
  COL_LAUNCH_BIN="$<TARGET_FILE:col-launch>"
  COL_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  COL_CONFIG_DIR="${CMAKE_SOURCE_DIR}/deploy/configs")
add_dependencies(security_test col-launch col-replay col-learner col-actor)
# col-train and col-launch on one config: the same metrics.csv (docs/operations.md).
col_test(parity_test SOURCES parity_test.cc LIBS col_dds col_envsim col_base col_proto)
target_compile_definitions(parity_test PRIVATE
  COL_LAUNCH_BIN="$<TARGET_FILE:col-launch>"
  COL_TRAIN_BIN="$<TARGET_FILE:col-train>"
  COL_CONFIG_DIR="${CMAKE_SOURCE_DIR}/deploy/configs")
add_dependencies(parity_test col-train col-launch col-replay col-learner col-actor)
include(${CMAKE_CURRENT_SOURCE_DIR}/netns_tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/docker_tests.cmake)
# col-pilot intervene in a col-launch run: takeover, refusal, timeout, accounting (docs/pilot.md).
col_test(intervene_test SOURCES intervene_test.cc ${COL_ASAN_OPTIONS_SRC} LIBS col_dds col_envsim col_proto)
target_compile_definitions(intervene_test PRIVATE
  COL_LAUNCH_BIN="$<TARGET_FILE:col-launch>"
  COL_PILOT_BIN="$<TARGET_FILE:col-pilot>"
  COL_CONFIG_DIR="${CMAKE_SOURCE_DIR}/deploy/configs")
add_dependencies(intervene_test col-launch col-replay col-learner col-actor col-pilot)
# col-pilot intervene --input keyboard|gamepad: its window under Xvfb, flown with xdotool key
# events (the binary) and SDL's virtual joystick (in process).
col_test(intervene_window_test SOURCES intervene_window_test.cc ${COL_ASAN_OPTIONS_SRC}
  LIBS col_pilot_intervene col_dds col_envsim col_envsim_render col_proto SDL2::SDL2)
target_compile_definitions(intervene_window_test PRIVATE
  COL_LAUNCH_BIN="$<TARGET_FILE:col-launch>"
  COL_PILOT_BIN="$<TARGET_FILE:col-pilot>"
  COL_CONFIG_DIR="${CMAKE_SOURCE_DIR}/deploy/configs")
add_dependencies(intervene_window_test col-launch col-replay col-learner col-actor col-pilot)
# One topology per domain (a second replay or learner refused) and absurd values
# rejected by a real col-replay (docs/reliability.md).
col_test(one_topology_test SOURCES one_topology_test.cc ${COL_ASAN_OPTIONS_SRC} LIBS col_dds col_envsim col_proto)
add_dependencies(one_topology_test col-replay col-learner)
# col-launch SIGKILLed: the children's final checkpoints, no process left, --clean.
col_test(launch_kill_test SOURCES launch_kill_test.cc ${COL_ASAN_OPTIONS_SRC} LIBS col_dds col_envsim col_proto)
target_compile_definitions(launch_kill_test PRIVATE
  COL_LAUNCH_BIN="$<TARGET_FILE:col-launch>"
  COL_CONFIG_DIR="${CMAKE_SOURCE_DIR}/deploy/configs")
add_dependencies(launch_kill_test col-launch col-replay col-learner col-actor)
# col-replay SIGKILLed three times and col-learner once: restarted from their
# checkpoints, the actors send again what the replay lacks, no transition is lost
# or stored twice, the actors take the restarted learner's weights.
col_test(service_kill_test SOURCES service_kill_test.cc ${COL_ASAN_OPTIONS_SRC} LIBS col_replay col_dds col_envsim col_proto)
target_compile_definitions(service_kill_test PRIVATE
  COL_LAUNCH_BIN="$<TARGET_FILE:col-launch>"
  COL_CONFIG_DIR="${CMAKE_SOURCE_DIR}/deploy/configs")
add_dependencies(service_kill_test col-launch col-replay col-learner col-actor)

# The replay, the learner and one actor each SIGSTOPped for 30 s in a run: no
# deadlock, each stall logged by the processes that wait, nothing lost.
col_test(stall_test SOURCES stall_test.cc ${COL_ASAN_OPTIONS_SRC} LIBS col_replay col_dds col_envsim col_proto)
target_compile_definitions(stall_test PRIVATE
  COL_LAUNCH_BIN="$<TARGET_FILE:col-launch>"
  COL_CONFIG_DIR="${CMAKE_SOURCE_DIR}/deploy/configs")
add_dependencies(stall_test col-launch col-replay col-learner col-actor)
