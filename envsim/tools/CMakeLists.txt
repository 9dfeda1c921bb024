# col-env: list, roll out, benchmark and record the environments of col_envsim.
add_executable(col-env col_env_main.cc)
target_link_libraries(col-env PRIVATE col_envsim col_base CLI11::CLI11 spdlog::spdlog)
target_compile_definitions(col-env PRIVATE COL_VERSION="${PROJECT_VERSION}")
col_warnings(col-env)
