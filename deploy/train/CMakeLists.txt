# col-train: the single-process composition root (every role in one process).
add_library(col_trainer STATIC trainer.cc)
target_link_libraries(col_trainer PUBLIC col_train_lib col_actors col_replay_client col_replay col_envsim)
col_warnings(col_trainer)
add_executable(col-train col_train_main.cc)
target_link_libraries(col-train PRIVATE col_trainer CLI11::CLI11)
col_warnings(col-train)
