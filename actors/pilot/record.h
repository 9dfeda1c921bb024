// col-pilot record: a person flies an environment in a window, in real time
// (one step per frame at the env's rate: the lander 50 frames/s, the quadrotor
// 10), and the episodes they keep go to a demonstration file (source human, the
// input device in its header) in the format col-env record writes, so col-train
// and col-launch take it as they take scripted demonstrations.
//
// Each episode waits for Start (Space / A) on its first frame; Pause holds it;
// Restart begins it again with the same seed; Discard drops it (also just after
// it ended) and moves to the next seed; Quit writes what was kept and stops.
// After every kept episode the file is rewritten whole (atomically), so a
// session that dies loses at most the episode in flight. Keys: controls.h.
// Not thread-safe: RunRecord owns the window and runs on the main thread.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <span>
#include <string>

#include "idl/base/status.h"

namespace CLI {
class App;
}  // namespace CLI

namespace col::pilot {

struct RecordConfig {
  std::string env = "lunar-lander-continuous";  // registry name or gym id
  int episodes = 5;                             // episodes to keep
  std::string out = "demos.pb";                 // demonstration file
  std::string input = "keyboard";               // keyboard | gamepad
  uint64_t seed = 0;  // the first episode's seed; each new episode (not a restart) takes the next
  std::string screenshot_dir = ".";  // where F12 writes col-pilot-<n>.png
};

// Registers `record` and its flags on `app`, bound to *config.
CLI::App* AddRecordCommand(CLI::App& app, RecordConfig* config);

// Where an episode is, as the frame hook sees it.
enum class RecordPhase { kReady, kFlying, kPaused, kEnded };

// Called once per frame before the input is read, with the observation the next
// step acts on: tests drive SDL's virtual joystick from it (a stand-in pilot).
using FrameHook = std::function<void(std::span<const float> obs, RecordPhase phase)>;

// Runs the session until `config.episodes` are kept, the person quits, or `stop`
// (SIGINT/SIGTERM) is set: then Cancelled, after writing what was kept.
// InvalidArgument for a bad flag or no display (the message names the fix).
Status RunRecord(const RecordConfig& config, const std::atomic<bool>& stop,
                 const FrameHook& hook = {});

}  // namespace col::pilot
