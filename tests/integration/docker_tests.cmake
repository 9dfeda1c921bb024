# The docker-compose topology on a real Docker engine (tests/integration/docker_test.sh).
# Included from tests/integration/CMakeLists.txt. Label `docker`: the default suites leave it
# out (deploy/test.sh runs ctest -LE docker); `deploy/test.sh --docker` builds the portable
# preset the image is made of and runs it, as CI's own step (docs/deploy.md, Containers).
# Not under the sanitizers: the image holds the portable Release binaries, not these.
if(NOT COL_SANITIZE)
  set(COL_DOCKER_BIN_DIR "${CMAKE_SOURCE_DIR}/build/portable/bin" CACHE PATH
      "Binaries the docker test builds its image from (the portable preset's, inside the source tree)")
  # Registered unconditionally: without root, docker.io, docker-compose or the portable
  # binaries it fails with the reason (it never skips).
  add_test(NAME docker_compose
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docker_test.sh --bin-dir ${COL_DOCKER_BIN_DIR})
  set_tests_properties(docker_compose PROPERTIES
    # The script's own deadline is 900 s after its start and its image build is bounded, so
    # its cleanup trap runs before this.
    TIMEOUT 1500
    RUN_SERIAL TRUE
    LABELS "integration;docker"
    ENVIRONMENT "COL_SOURCE_DIR=${CMAKE_SOURCE_DIR};COL_BINARY_DIR=${CMAKE_BINARY_DIR}")
endif()
