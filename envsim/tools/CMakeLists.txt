# col-env's subcommands: list, roll out, benchmark, record, inspect and render the
# environments of col_envsim. One source per subcommand (*_command.cc); the binary's
# main (deploy/env/col_env_main.cc) only dispatches.
add_library(col_env_commands STATIC command.cc list_command.cc rollout_command.cc
                                    reset_info_command.cc bench_command.cc record_command.cc
                                    inspect_command.cc render_command.cc)
target_link_libraries(col_env_commands PUBLIC col_envsim col_envsim_render col_base CLI11::CLI11
                                       PRIVATE spdlog::spdlog)
target_compile_definitions(col_env_commands PRIVATE COL_VERSION="${PROJECT_VERSION}")
col_warnings(col_env_commands)
