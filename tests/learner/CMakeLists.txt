col_test(learner_test
  SOURCES mlp_test.cc adam_test.cc snapshot_test.cc finite_test.cc losses_test.cc col_learner_test.cc
  LIBS col_learner)
col_bench(learner_bench SOURCES learner_bench.cc LIBS col_learner)
col_test(train_test SOURCES run_files_test.cc configs_test.cc resume_test.cc learner_role_test.cc
  dapg_train_test.cc weights_hold_test.cc
  LIBS col_trainer col_learner_service)
col_test(dapg_test
  SOURCES dapg_math_test.cc dapg_gae_test.cc dapg_learner_test.cc on_policy_episodes_test.cc
  LIBS col_learner col_envsim)
