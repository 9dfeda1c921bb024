// col-pilot intervene: one more DDS participant in a running col-launch
// topology. It lists the actors it sees (from their col/stats), watches one
// (its live state on col/actor_live), takes control, flies it with a
// PilotInput (the scripted stand-in, or a person at the window's keyboard or
// game controller) and gives it back (col/pilot_commands), then reports how many
// steps it drove and the send-to-apply latency of its actions. While holding
// control the pilot is the clock: one action per frame at the actor's
// real-time pace, each answering the newest state. docs/pilot.md has the
// protocol; RunIntervene has one owner thread, `stop` may be set from a signal
// handler.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

#include "actors/pilot/scripted_input.h"
#include "actors/pilot/window_input.h"
#include "idl/base/status.h"
#include "idl/dds/participant.h"

namespace CLI {
class App;
}

namespace col::pilot {

struct InterveneConfig {
  uint32_t actor_id = 0;             // the actor to watch and fly (col-actor/<id>)
  std::string input = "scripted";    // where actions come from: scripted | keyboard | gamepad
  ScriptedInputConfig scripted;      // --input scripted: expert, take/hold/watch steps
  std::string screenshot_dir = ".";  // --input keyboard|gamepad: where F12 writes screenshots
  double wait_seconds = 30;          // longest wait for the actor to appear and stream
  int heartbeat_ms = 100;            // heartbeat period (the actor's timeout is 500 ms)
  std::string name;                  // pilot name; "": col-pilot/<host>/<pid>
  dds::ParticipantConfig dds;        // profile, domain
};

// Adds the "intervene" subcommand and its flags to `app`, bound to `config`
// (which outlives the parse). Returns the subcommand (ask it `parsed()`).
CLI::App* AddInterveneCommand(CLI::App& app, InterveneConfig* config);

// Watches, flies and releases the actor. InvalidArgument (exit 2) for an actor
// id that is not there or cannot be flown (the message lists the actors
// there are); FailedPrecondition when another pilot holds it; Unavailable when
// no actor shows up in wait_seconds; Cancelled when `stop` ends it (control is
// given back first).
// `hook`, when set, is called once per frame before the input reads its
// devices, with what the input is shown: tests drive SDL's virtual joystick
// from it (a stand-in person at `--input gamepad`).
using InterveneHook = std::function<void(const PilotView& view)>;
Status RunIntervene(const InterveneConfig& config, const std::atomic<bool>& stop,
                    const InterveneHook& hook = {});

}  // namespace col::pilot
