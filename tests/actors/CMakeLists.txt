col_test(actors_noise_test SOURCES noise_test.cc LIBS col_actors_noise)
col_test(actors_test SOURCES actor_test.cc adder_test.cc credit_gate_test.cc intervention_test.cc retained_chunks_test.cc
  takeover_test.cc LIBS col_actors col_learner)

# col-pilot record: the key and stick maps, intervene's replica of a streamed
# episode, and the real window under Xvfb,
# flown by xdotool key events (the binary) and SDL's virtual joystick (in process).
col_test(pilot_test SOURCES pilot/controls_test.cc pilot/live_replica_test.cc pilot/record_keyboard_test.cc
         pilot/record_gamepad_test.cc LIBS col_pilot_intervene col_pilot_record col_envsim_render SDL2::SDL2)
if(TARGET col-pilot)
  add_dependencies(pilot_test col-pilot)
  target_compile_definitions(pilot_test PRIVATE COL_PILOT_BINARY="$<TARGET_FILE:col-pilot>")
endif()
