# col-env: envsim's tool (its subcommands are col_env_commands, envsim/tools). Its
# main is composed here because `render --policy checkpoint:RUN_DIR` acts with the
# actors' NetworkPolicy, which envsim may not see.
add_executable(col-env col_env_main.cc checkpoint_policy.cc)
target_link_libraries(col-env PRIVATE col_env_commands col_actors col_train_lib col_base CLI11::CLI11
                                      spdlog::spdlog)
col_warnings(col-env)
