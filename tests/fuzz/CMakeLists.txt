# libFuzzer targets, one per decoder of bytes from outside (docs/fuzzing.md). Built only by the
# `fuzz` preset (COL_FUZZ: clang-14, every library with -fsanitize=fuzzer-no-link,address,
# undefined); `cmake --build --preset fuzz --target col_fuzz` builds the targets and the real
# binaries the seed corpora come from, `ctest --preset fuzz` (label fuzz) makes the seeds and runs
# each target for COL_FUZZ_SECONDS.
set(COL_FUZZ_SECONDS 20 CACHE STRING "Seconds each fuzz target runs under ctest -L fuzz")
set(COL_FUZZ_SEEDS ${CMAKE_CURRENT_BINARY_DIR}/seeds)
set(COL_FUZZ_WIRE_SRC ${CMAKE_SOURCE_DIR}/idl/dds/wire.cc)

add_custom_target(col_fuzz)
add_dependencies(col_fuzz col-env col-train)

# Makes the seed corpora from a short real run (col-env record, col-train): a ctest fixture.
add_executable(fuzz_seed_maker make_seeds.cc ${COL_FUZZ_WIRE_SRC})
target_link_libraries(fuzz_seed_maker PRIVATE col_train_lib col_replay col_envsim)
col_warnings(fuzz_seed_maker)
add_dependencies(col_fuzz fuzz_seed_maker)
add_test(NAME fuzz_seeds
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/make_seeds.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
                 ${CMAKE_SOURCE_DIR} ${COL_FUZZ_SEEDS})
set_tests_properties(fuzz_seeds PROPERTIES LABELS fuzz FIXTURES_SETUP fuzz_seeds TIMEOUT 300)

# col_fuzzer(name LIBS ... [SOURCES ...]): tests/fuzz/<name>_fuzz.cc as the executable
# <name>_fuzz and the ctest fuzz_<name>, which runs it on seeds/<name> for COL_FUZZ_SECONDS.
function(col_fuzzer name)
  cmake_parse_arguments(F "" "" "LIBS;SOURCES" ${ARGN})
  add_executable(${name}_fuzz ${name}_fuzz.cc ${F_SOURCES})
  target_link_libraries(${name}_fuzz PRIVATE ${F_LIBS})
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  col_warnings(${name}_fuzz)
  add_dependencies(col_fuzz ${name}_fuzz)
  add_test(NAME fuzz_${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh $<TARGET_FILE:${name}_fuzz>
                   ${COL_FUZZ_SEEDS}/${name} ${CMAKE_CURRENT_BINARY_DIR}/work/${name}
                   -max_total_time=${COL_FUZZ_SECONDS})
  set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz FIXTURES_REQUIRED fuzz_seeds
                       TIMEOUT 300)
endfunction()

col_fuzzer(dds_payload LIBS col_proto col_base SOURCES ${COL_FUZZ_WIRE_SRC})
col_fuzzer(demo_file LIBS col_envsim)
col_fuzzer(replay_checkpoint LIBS col_replay)
col_fuzzer(learner_checkpoint LIBS col_train_lib)
col_fuzzer(weight_snapshot LIBS col_actors col_learner SOURCES ${COL_FUZZ_WIRE_SRC})
col_fuzzer(toml_config LIBS col_train_lib CLI11::CLI11)
