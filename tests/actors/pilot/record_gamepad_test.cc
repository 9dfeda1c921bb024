// col-pilot record flown with a game controller: SDL's virtual joystick (a
// standard-layout controller inside this process) driven by the stand-in pilot,
// the lander's heuristic, through the frame hook, in a real window under Xvfb.
// Every recorded action is the heuristic's for the recorded observation, through
// the stick map and its 16-bit axes, and the episodes land as the heuristic does.
#include <SDL.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <vector>

#include "actors/pilot/record.h"
#include "envsim/demo_file.h"
#include "envsim/environment.h"
#include "envsim/expert.h"
#include "tests/actors/pilot/xvfb.h"

#ifdef COL_SANITIZED
// LeakSanitizer off for pilot_test (read by the sanitizer runtime at exit): the
// in-process window leaves SDL2's 240 bytes in an unloaded module that no
// suppression can name (tests/actors/pilot/xvfb.h, PilotEnv). ASan stays on.
extern "C" int __lsan_is_turned_off() { return 1; }
#endif

namespace col::pilot {
namespace {

namespace fs = std::filesystem;

// The stand-in pilot's hands on the virtual controller.
class VirtualGamepadPilot {
 public:
  VirtualGamepadPilot()
      : expert_(envsim::MakeExpert("lunar-lander-continuous", "heuristic").value()) {}

  void Frame(std::span<const float> obs, RecordPhase phase) {
    if (stick_ == nullptr) {  // SDL is up once the window is: plug the controller in
      const int index = SDL_JoystickAttachVirtual(
          SDL_JOYSTICK_TYPE_GAMECONTROLLER, SDL_CONTROLLER_AXIS_MAX, SDL_CONTROLLER_BUTTON_MAX, 0);
      ASSERT_GE(index, 0) << SDL_GetError();
      stick_ = SDL_JoystickOpen(index);
      ASSERT_NE(stick_, nullptr) << SDL_GetError();
    }
    // A on the ready and the end frames (pressed on one frame, released on the next).
    const bool press = (phase == RecordPhase::kReady || phase == RecordPhase::kEnded) && !a_down_;
    SDL_JoystickSetVirtualButton(stick_, SDL_CONTROLLER_BUTTON_A, press ? 1 : 0);
    a_down_ = press;
    float action[2] = {0, 0};
    if (phase == RecordPhase::kFlying) {
      expert_->Act(obs, action);
      action[0] = std::clamp(action[0], -1.0f, 1.0f);
      action[1] = std::clamp(action[1], -1.0f, 1.0f);
    }
    // SDL's y axes point down: pushing the stick up is negative.
    SDL_JoystickSetVirtualAxis(stick_, SDL_CONTROLLER_AXIS_LEFTY,
                               static_cast<Sint16>(std::lround(-action[0] * 32767)));
    SDL_JoystickSetVirtualAxis(stick_, SDL_CONTROLLER_AXIS_LEFTX,
                               static_cast<Sint16>(std::lround(action[1] * 32767)));
  }

 private:
  std::unique_ptr<envsim::Expert> expert_;
  SDL_Joystick* stick_ = nullptr;  // closed by SDL_Quit with the window
  bool a_down_ = false;
};

TEST(RecordGamepad, VirtualControllerFlownByTheHeuristicIsRecordedAsHuman) {
  Xvfb x;
  ASSERT_FALSE(x.display().empty()) << "Xvfb did not start";
  ASSERT_EQ(::setenv("DISPLAY", x.display().c_str(), 1), 0);
  const fs::path dir = fs::temp_directory_path() / ("col_pilot_pad_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  RecordConfig config;
  config.env = "lunar-lander-continuous";
  config.episodes = 2;
  config.seed = 20;
  config.input = "gamepad";
  config.out = (dir / "pad.pb").string();
  VirtualGamepadPilot pilot;
  std::atomic<bool> stop{false};
  const Status s = RunRecord(config, stop, [&](std::span<const float> obs, RecordPhase phase) {
    pilot.Frame(obs, phase);
  });
  ::unsetenv("DISPLAY");
  ASSERT_TRUE(s.ok()) << s.ToString();

  auto file = envsim::ReadDemoFile(config.out);
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  EXPECT_EQ(file->header.source(), DEMO_SOURCE_HUMAN);
  EXPECT_EQ(file->header.input_device(), "gamepad: Virtual Controller");
  ASSERT_EQ(file->episodes.size(), 2u);

  auto expert = envsim::MakeExpert("lunar-lander-continuous", "heuristic");
  auto env = envsim::MakeEnvironment("lunar-lander-continuous");
  ASSERT_TRUE(expert.ok() && env.ok());
  for (size_t e = 0; e < file->episodes.size(); ++e) {
    const DemoEpisode& ep = file->episodes[e];
    EXPECT_EQ(ep.seed(), 20u + e);
    // The first step flies on the frame A was pressed, with the stick at rest.
    EXPECT_EQ(ep.action(0), 0.0f);
    EXPECT_EQ(ep.action(1), 0.0f);
    int matching = 0;
    for (uint32_t t = 1; t < ep.num_steps(); ++t) {
      float want[2];
      (*expert)->Act({ep.obs().data() + 8 * t, 8}, want);
      const bool same = std::fabs(ep.action(2 * t) - std::clamp(want[0], -1.0f, 1.0f)) < 1e-4 &&
                        std::fabs(ep.action(2 * t + 1) - std::clamp(want[1], -1.0f, 1.0f)) < 1e-4;
      matching += same;
    }
    EXPECT_EQ(matching, static_cast<int>(ep.num_steps()) - 1)
        << "episode " << e << ": the stick carried every later action";
    // The heuristic offline on the same seed.
    std::vector<float> obs(8), action(2);
    (*env)->Reset(ep.seed(), obs);
    double offline = 0;
    envsim::StepResult r;
    do {
      (*expert)->Act(obs, action);
      r = (*env)->Step(action, obs);
      offline += r.reward;
    } while (!r.terminated && !r.truncated);
    EXPECT_EQ(ep.end(), END_LANDED) << "episode " << e;
    EXPECT_NEAR(ep.episode_return(), offline, 25.0) << "episode " << e;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace col::pilot
