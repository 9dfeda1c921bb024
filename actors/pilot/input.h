// PilotInput: where a pilot's actions and decisions come from, once per frame:
// the scripted stand-in (scripted_input.h) or a person at a window's keyboard
// or game controller (window_input.h). Not thread-safe: one owner (the pilot's
// frame loop).
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "idl/proto/pilot.pb.h"

namespace col::pilot {

// What the pilot sees at one frame.
struct PilotView {
  const ActorLive* live = nullptr;   // the newest state with a step (never null in Frame)
  bool holding = false;              // this pilot holds control (the actor said so)
  uint64_t watched_steps = 0;        // steps seen since watching started
  uint32_t hold_steps = 0;           // steps this pilot drove in its current hold
  uint64_t steps_since_release = 0;  // steps seen since this pilot last gave control back
  bool released = false;             // this pilot has held control and given it back
  bool asking = false;               // a take-over was sent and not answered yet
  std::string refusal;               // the actor's last refusal of a take-over ("": none)
};

// What the pilot wants at this frame besides its action.
struct PilotIntent {
  bool take_control = false;  // ask for control (with this frame's action)
  bool give_back = false;     // give control back to the policy
  bool quit = false;          // stop watching and leave
  // With take_control: the actor gives control back after this many steps (0: on give_back).
  uint32_t max_steps = 0;
};

class PilotInput {
 public:
  virtual ~PilotInput() = default;
  // One frame: writes the action for the state shown (`view.live->step().next_obs()`,
  // the observation the next step acts on) into `action` (action_dim values) and
  // says what the pilot wants.
  virtual PilotIntent Frame(const PilotView& view, std::span<float> action) = 0;
  // The device, for the expert buffer's source and logs: "scripted:heuristic", "keyboard".
  virtual std::string device() const = 0;
  // Every message of the watched actor that carries a step, in the order
  // streamed, before the Frame that shows it (a window's replica of the
  // environment steps with each). Default: ignored.
  virtual void Observe(const ActorLive& live) { (void)live; }
  // false: a refused take-over ends the run (FailedPrecondition). true: a
  // person is told (PilotView::refusal) and may ask again.
  virtual bool interactive() const { return false; }
};

}  // namespace col::pilot
