# col_actors: the actor side (adder, rollout loop).
add_library(col_actors STATIC adder.cc)
target_link_libraries(col_actors PUBLIC col_envsim col_base col_proto)
col_warnings(col_actors)
