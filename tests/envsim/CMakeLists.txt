file(GLOB COL_ENVSIM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
if(COL_ENVSIM_TESTS)
  col_test(envsim_test SOURCES ${COL_ENVSIM_TESTS} LIBS col_envsim col_files)
endif()
file(GLOB COL_ENVSIM_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
if(COL_ENVSIM_BENCHES)
  col_bench(envsim_bench SOURCES ${COL_ENVSIM_BENCHES} LIBS col_envsim)
endif()
# col_env_test.cc runs the col-env binary, so the test target needs it built.
if(TARGET envsim_test AND TARGET col-env)
  add_dependencies(envsim_test col-env)
  target_compile_definitions(envsim_test PRIVATE COL_ENV_BINARY="$<TARGET_FILE:col-env>")
endif()

# The renderers, their image files and col-env render (it runs the binary).
col_test(render_test SOURCES render/renderer_test.cc render/image_file_test.cc
                             render/render_command_test.cc
         LIBS col_envsim_render GIF::GIF)
if(TARGET col-env)
  add_dependencies(render_test col-env)
  target_compile_definitions(render_test PRIVATE COL_ENV_BINARY="$<TARGET_FILE:col-env>")
endif()
