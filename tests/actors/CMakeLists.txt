col_test(actors_noise_test SOURCES noise_test.cc LIBS col_actors_noise)
col_test(actors_test SOURCES actor_test.cc adder_test.cc credit_gate_test.cc intervention_test.cc
  takeover_test.cc LIBS col_actors col_learner)
