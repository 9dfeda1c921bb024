col_test(actors_test SOURCES adder_test.cc LIBS col_actors)
