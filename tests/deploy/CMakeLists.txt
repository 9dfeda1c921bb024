# Consistency of the deploy files: docker-compose.yml validates, and the compose
# services, the netns scripts and the DDS profiles name the same processes,
# flags and profiles (deploy/topology.env is their one source).
add_test(NAME deploy_topology_check
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/topology_check.sh
                 --bin-dir ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(deploy_topology_check PROPERTIES
  TIMEOUT 120
  LABELS "deploy"
  ENVIRONMENT "COL_SOURCE_DIR=${CMAKE_SOURCE_DIR}")

# col-launch's supervisor and Discovery Server helpers (no DDS).
if(TARGET col_launch_lib)
  col_test(launch_test SOURCES launch_test.cc LIBS col_launch_lib)
endif()

# col-launch's topology builder: every child's command line from a TrainConfig.
if(TARGET col_launch_topology)
  col_test(launch_topology_test SOURCES topology_test.cc LIBS col_launch_topology)
endif()

# Every binary given bad flags and bad files exits 1 or 2 with a message, never aborts.
add_test(NAME bad_input_sweep
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bad_input_sweep.sh --bin-dir ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(bad_input_sweep PROPERTIES TIMEOUT 300 LABELS "deploy")

# deploy/reproduce.sh on a tiny budget: the Table-1 grid stopped, resumed, skipped,
# its results.md and figure (docs/results.md, "Reproducing the paper"). Release only:
# it drives col-train, whose code the sanitized suite covers through its own tests.
if(NOT COL_SANITIZE)
  add_test(NAME reproduce_grid
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reproduce_test.sh --bin-dir ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties(reproduce_grid PROPERTIES
    TIMEOUT 600
    LABELS "deploy"
    ENVIRONMENT "COL_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endif()
