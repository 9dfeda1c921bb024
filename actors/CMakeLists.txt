# col_actors_noise: exploration noise for the actors (one implementation per file).
add_library(col_actors_noise STATIC noise/gaussian.cc noise/ornstein_uhlenbeck.cc)
target_link_libraries(col_actors_noise PUBLIC col_base)
col_warnings(col_actors_noise)

# col_actors: the actor side: adder, rollout loop, the policy backed by the
# learner's network, and the actor service.
add_library(col_actors STATIC actor.cc adder.cc credit_gate.cc environment_loop.cc
  intervention_adder.cc network_policy.cc noise_factory.cc retained_chunks.cc takeover.cc)
target_link_libraries(col_actors PUBLIC col_envsim col_actors_noise col_base col_core col_proto
  PRIVATE col_learner)
col_warnings(col_actors)

add_library(col_actor_service STATIC actor_service.cc credit_pacer.cc pilot_seat.cc)
target_link_libraries(col_actor_service PUBLIC col_actors col_dds_clients)
col_warnings(col_actor_service)

add_executable(col-actor tools/col_actor_main.cc ${COL_ASAN_OPTIONS_SRC})
target_link_libraries(col-actor PRIVATE col_actor_service CLI11::CLI11)
col_warnings(col-actor)

# col-pilot: a person at the controls (actors/pilot/). `record`: fly an
# environment in an SDL2 window and record demonstrations (actors/pilot/record.h);
# `intervene`: take over a live actor over DDS (actors/pilot/intervene.h).
add_library(col_pilot_record STATIC pilot/controls.cc pilot/record.cc pilot/window.cc)
target_link_libraries(col_pilot_record PUBLIC col_envsim col_envsim_render col_base col_proto
  PRIVATE SDL2::SDL2 CLI11::CLI11)
target_compile_definitions(col_pilot_record PRIVATE COL_VERSION="${PROJECT_VERSION}")
col_warnings(col_pilot_record)

add_library(col_pilot_intervene STATIC pilot/intervene.cc pilot/scripted_input.cc
  pilot/live_replica.cc pilot/window_input.cc)
target_link_libraries(col_pilot_intervene PUBLIC col_pilot_record col_envsim col_envsim_render col_dds
  col_base col_proto PRIVATE CLI11::CLI11)
col_warnings(col_pilot_intervene)

add_executable(col-pilot pilot/col_pilot_main.cc ${COL_ASAN_OPTIONS_SRC})
target_link_libraries(col-pilot PRIVATE col_pilot_record col_pilot_intervene CLI11::CLI11)
col_warnings(col-pilot)
