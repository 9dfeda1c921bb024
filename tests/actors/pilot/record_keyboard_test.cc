// col-pilot record under Xvfb, flown with real X key events (xdotool): a fixed
// key script stands in for the person (it cannot see the state; it waits for the
// summary line a person would read). The file holds the episodes kept, with
// source human and the keyboard in its header, and the same actions replayed
// offline give the same episode.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "envsim/demo_file.h"
#include "envsim/environment.h"
#include "envsim/render/image_file.h"
#include "tests/actors/pilot/xvfb.h"
#include "tests/integration/launch_util.h"

namespace col::pilot {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

class RecordKeyboardTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("col_pilot_kb_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    ::unsetenv("DISPLAY");  // the child gets the test's Xvfb display, never the desktop's
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Log() const {
    std::ifstream in(dir_ / "pilot.log");
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  // Waits until the log says `text` (the line a person reads in the terminal).
  bool WaitFor(const std::string& text, std::chrono::seconds budget = 40s) const {
    const auto end = std::chrono::steady_clock::now() + budget;
    while (std::chrono::steady_clock::now() < end) {
      if (Log().find(text) != std::string::npos) return true;
      std::this_thread::sleep_for(50ms);
    }
    return false;
  }
  // Runs xdotool on the test's display.
  int Xdo(const std::string& args) const {
    return std::system(
        ("DISPLAY=" + display_ + " timeout 20 xdotool " + args + " >/dev/null 2>&1").c_str());
  }

  fs::path dir_;
  std::string display_;
};

TEST_F(RecordKeyboardTest, KeyScriptEpisodesAreKeptAsHumanDemonstrations) {
  Xvfb xvfb;
  ASSERT_FALSE(xvfb.display().empty()) << "Xvfb did not start";
  display_ = xvfb.display();
  const std::string out = (dir_ / "human.pb").string();
  integration::ChildProcess pilot(COL_PILOT_BINARY,
                                  {"record", "--env", "lunar-lander-continuous", "--episodes", "2",
                                   "--seed", "10", "--out", out, "--screenshot-dir", dir_.string()},
                                  (dir_ / "pilot.log").string(), PilotEnv(display_));
  // The window, then the pointer into it: without a window manager the keyboard
  // focus follows the pointer.
  ASSERT_EQ(Xdo("search --sync --name 'col-pilot record' mousemove --window %1 300 200"), 0)
      << Log();
  std::this_thread::sleep_for(300ms);

  // Episode 1 (seed 10): main engine, then the right-pushing side engine, a screenshot.
  ASSERT_EQ(Xdo("key space"), 0);
  Xdo("keydown Up");
  std::this_thread::sleep_for(400ms);
  Xdo("keyup Up keydown Right");
  std::this_thread::sleep_for(300ms);
  Xdo("key F12");
  Xdo("keyup Right");
  ASSERT_TRUE(WaitFor("episode 1/2")) << Log();
  // Episode 2 (seed 11) is discarded in flight; seed 12 is flown with Left.
  Xdo("key space");
  std::this_thread::sleep_for(200ms);
  Xdo("key space");
  std::this_thread::sleep_for(300ms);
  Xdo("key BackSpace");
  ASSERT_TRUE(WaitFor("discarded")) << Log();
  Xdo("key space");
  Xdo("keydown Left");
  std::this_thread::sleep_for(300ms);
  Xdo("keyup Left");
  ASSERT_TRUE(WaitFor("episode 2/2")) << Log();
  Xdo("key space");
  ASSERT_EQ(pilot.Wait(20s), 0) << Log();
  const std::string log = Log();
  EXPECT_NE(log.find("(seed 11) discarded"), std::string::npos) << log;
  EXPECT_NE(log.find("wrote 2 episodes (human, keyboard)"), std::string::npos) << log;

  auto file = envsim::ReadDemoFile(out);
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  EXPECT_EQ(file->header.source(), DEMO_SOURCE_HUMAN);
  EXPECT_EQ(file->header.input_device(), "keyboard");
  ASSERT_EQ(file->episodes.size(), 2u);
  EXPECT_EQ(file->episodes[0].seed(), 10u);
  EXPECT_EQ(file->episodes[1].seed(), 12u);

  auto env = envsim::MakeEnvironment("lunar-lander-continuous");
  ASSERT_TRUE(env.ok());
  for (size_t e = 0; e < 2; ++e) {
    const DemoEpisode& ep = file->episodes[e];
    int main_engine = 0, right = 0, left = 0;
    for (uint32_t t = 0; t < ep.num_steps(); ++t) {
      const float a0 = ep.action(2 * t), a1 = ep.action(2 * t + 1);
      EXPECT_TRUE(a0 == -1.0f || a0 == 1.0f) << "keys give full or no main engine";
      EXPECT_TRUE(a1 == -1.0f || a1 == 0.0f || a1 == 1.0f);
      main_engine += a0 == 1.0f;
      right += a1 == 1.0f;
      left += a1 == -1.0f;
    }
    if (e == 0) {
      EXPECT_GT(main_engine, 8) << "Up held 0.4 s at 50 steps/s";
      EXPECT_GT(right, 5);
      EXPECT_EQ(left, 0);
    } else {
      EXPECT_EQ(main_engine, 0);
      EXPECT_GT(left, 5);
    }
    // The same actions offline: the same observations and return.
    std::vector<float> obs(8);
    (*env)->Reset(ep.seed(), obs);
    double ret = 0;
    for (uint32_t t = 0; t < ep.num_steps(); ++t) {
      for (int i = 0; i < 8; ++i)
        ASSERT_EQ(obs[i], ep.obs(8 * t + i)) << "episode " << e << " step " << t;
      const envsim::StepResult r = (*env)->Step({ep.action().data() + 2 * t, 2}, obs);
      ret += r.reward;
      ASSERT_EQ(r.terminated, ep.terminal(t));
    }
    EXPECT_NEAR(ret, ep.episode_return(), 1e-3);
  }

  // The screenshot is the real window's pixels: the 600 x 400 viewport with the lander in it.
  auto shot = envsim::ReadPng((dir_ / "col-pilot-1.png").string());
  ASSERT_TRUE(shot.ok()) << shot.status().ToString() << "\n" << log;
  EXPECT_EQ(shot->width, 600);
  EXPECT_EQ(shot->height, 400);
  int purple = 0;
  for (int y = 0; y < shot->height; ++y) {
    for (int x = 0; x < shot->width; ++x) {
      const uint8_t* p = shot->at(x, y);
      purple += std::abs(p[0] - 128) < 4 && std::abs(p[1] - 102) < 4 && std::abs(p[2] - 230) < 4;
    }
  }
  EXPECT_GT(purple, 300) << "the lander's hull";
}

TEST_F(RecordKeyboardTest, WithoutADisplayItSaysSoAndNamesTheFix) {
  const std::string cmd = "env -u DISPLAY -u WAYLAND_DISPLAY -u SDL_VIDEODRIVER " +
                          std::string(COL_PILOT_BINARY) + " record --env quadrotor-landing --out " +
                          (dir_ / "x.pb").string() + " > " + (dir_ / "pilot.log").string() +
                          " 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  const std::string log = Log();
  EXPECT_NE(log.find("no display"), std::string::npos) << log;
  EXPECT_NE(log.find("xvfb-run"), std::string::npos) << log;
  EXPECT_NE(log.find("col-env render"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir_ / "x.pb"));
}

TEST_F(RecordKeyboardTest, BadFlagsExitTwo) {
  for (const std::string args :
       {"--env nope --out x.pb", "--env quadrotor-landing --input mouse --out x.pb",
        "--env quadrotor-landing --episodes 0 --out x.pb"}) {
    const std::string cmd = std::string(COL_PILOT_BINARY) + " record " + args + " > " +
                            (dir_ / "pilot.log").string() + " 2>&1";
    const int status = std::system(cmd.c_str());
    EXPECT_EQ(WEXITSTATUS(status), 2) << args << ": " << Log();
  }
}

}  // namespace
}  // namespace col::pilot
