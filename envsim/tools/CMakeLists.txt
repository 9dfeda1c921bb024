# col-env: list, roll out, benchmark and record the environments of col_envsim.
# One source per subcommand (*_command.cc); col_env_main.cc only dispatches.
add_executable(col-env col_env_main.cc command.cc list_command.cc rollout_command.cc
                       reset_info_command.cc bench_command.cc record_command.cc inspect_command.cc)
target_link_libraries(col-env PRIVATE col_envsim col_base CLI11::CLI11 spdlog::spdlog)
target_compile_definitions(col-env PRIVATE COL_VERSION="${PROJECT_VERSION}")
col_warnings(col-env)
