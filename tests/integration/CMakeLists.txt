# Integration tests across processes.
include(${CMAKE_CURRENT_SOURCE_DIR}/netns_tests.cmake)
# The deploy consistency checks, until tests/CMakeLists.txt lists "deploy" itself
# (tests/deploy/CMakeLists.txt registers its tests once either way).
add_subdirectory(${CMAKE_SOURCE_DIR}/tests/deploy ${CMAKE_BINARY_DIR}/tests/integration/deploy)
