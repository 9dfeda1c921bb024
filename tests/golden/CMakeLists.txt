# The bit-for-bit pin of col-train's behaviour (see golden_test.cc). Release only:
# the recorded numbers are those of the optimised build on this CPU.
if(NOT COL_SANITIZE)
  col_test(golden_test SOURCES golden_test.cc LIBS col_envsim col_files)
  target_compile_definitions(golden_test PRIVATE COL_TRAIN_BIN="$<TARGET_FILE:col-train>"
    COL_SOURCE_DIR_STR="${CMAKE_SOURCE_DIR}")
  add_dependencies(golden_test col-train)
endif()
