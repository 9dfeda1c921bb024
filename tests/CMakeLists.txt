include(GoogleTest)

# col_test(name SOURCES... LIBS...): one gtest binary registered with ctest.
function(col_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main GTest::gmock)
  col_warnings(${name})
  if(COL_SANITIZE)
    # End-to-end tests give their runs smaller budgets and longer deadlines.
    target_compile_definitions(${name} PRIVATE COL_SANITIZED=1)
  endif()
  # Tests find shipped files (deploy/, ../shared) through COL_SOURCE_DIR; binaries
  # they run are passed in at compile time ($<TARGET_FILE:...>).
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "COL_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endfunction()

# col_bench(name SOURCES... LIBS...): a Google Benchmark binary (not run by ctest);
# benchmark_main provides main(), so bench sources define no BENCHMARK_MAIN.
function(col_bench name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE ${B_LIBS} benchmark::benchmark_main)
  col_warnings(${name})
endfunction()

col_test(base_test
  SOURCES base/status_test.cc base/log_test.cc base/checkpoint_file_test.cc base/subprocess_test.cc
          base/signals_test.cc base/stall_watch_test.cc
          base/main_runner_test.cc base/toml_config_test.cc proto/roundtrip_test.cc
  LIBS col_base col_proto col_files CLI11::CLI11)

foreach(sub dds envsim replay learner actors integration deploy bench golden style python)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
