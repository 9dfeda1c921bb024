col_test(actors_noise_test SOURCES noise_test.cc LIBS col_actors_noise)
