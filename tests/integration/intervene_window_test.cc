// A person flying a live actor from col-pilot's window, end to end and
// headless: col-launch runs a short CoL run (col-replay, col-learner, 1 actor)
// on a DDS domain of its own on loopback; `col-pilot intervene --input keyboard`
// opens its window on the test's own Xvfb and watches actor 0; real X key events
// (xdotool) stand in for the person: Space takes control, F12 saves a
// screenshot, Up held for a while fires the main engine, Space gives control
// back, Esc leaves. The test observes the wire and checks that the window drew the actor's
// real episode (its replica in lockstep with the stream, never diverged), that
// the replay's expert buffer grew by exactly the steps the pilot reported, with
// the actions the keys map to, that actor 0 went back to its policy, that the run
// finished, and that the screenshot shows the lander (it is left as
// intervene_window.png in the test's working directory for a person to look at).
// The gamepad variant runs the pilot in this process (SDL's virtual joystick is
// the process's own): the lander's heuristic moves its sticks from the frame
// hook, A takes control and gives it back, Back leaves.
#include <SDL.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "actors/pilot/intervene.h"
#include "envsim/expert.h"
#include "envsim/render/image_file.h"
#include "idl/dds/participant.h"
#include "idl/dds/reader.h"
#include "idl/dds/topics.h"
#include "idl/proto/pilot.pb.h"
#include "idl/proto/replay.pb.h"
#include "idl/proto/stats.pb.h"
#include "tests/actors/pilot/xvfb.h"
#include "tests/dds/domain_lease.h"
#include "tests/integration/launch_util.h"

#ifdef COL_SANITIZED
// LeakSanitizer off for this binary (read by the sanitizer runtime at exit): the
// in-process window leaves SDL2's 240 bytes in an unloaded module that no
// suppression can name (tests/actors/pilot/xvfb.h, PilotEnv). ASan stays on.
extern "C" int __lsan_is_turned_off() { return 1; }
#endif

namespace col {
namespace {

using integration::ChildProcess;
using integration::NumberAfter;
using integration::ProcessesMentioning;
using integration::ReadFile;
using integration::RemoveUnusedPortsOfDomain;
using integration::ShmFilesOfDomain;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

constexpr std::chrono::seconds kRunDeadline{integration::kSanitized ? 480 : 300};

class InterveneWindowTest : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = dds::testing::LeaseDomainId();
    dir_ = (std::filesystem::temp_directory_path() /
            ("col-intervene-window." + std::to_string(::getpid()) + "." +
             ::testing::UnitTest::GetInstance()->current_test_info()->name()))
               .string();
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    demos_ = dir_ + "/demos.pb";
    const Status demos = integration::WriteHeuristicDemos(demos_, 3);
    ASSERT_TRUE(demos.ok()) << demos.ToString();
    for (const auto& f : ShmFilesOfDomain(domain_)) shm_before_.insert(f);
    dds::ParticipantConfig pc;
    pc.domain_id = domain_;
    pc.name = "intervene-window-test-observer";
    auto p = dds::Participant::Create(pc);
    ASSERT_TRUE(p.ok()) << p.status().ToString();
    observer_ = std::move(*p);
    ::unsetenv("DISPLAY");  // the pilot gets the test's Xvfb display, never the desktop's
  }
  void TearDown() override {
    observer_.reset();
    RemoveUnusedPortsOfDomain(domain_, shm_before_);
    if (!HasFailure()) std::filesystem::remove_all(dir_);  // the logs of a failed run stay
  }
  std::string PilotLog() const { return ReadFile(dir_ + "/pilot.log"); }
  // The run: one actor, so the run cannot end while the pilot watches (a watched
  // actor steps at 50 steps/s; the pilot may wait up to a whole episode, 20 s,
  // before it can draw one), and goes back to full speed when the pilot leaves.
  std::vector<std::string> RunArgs(const std::string& out) const {
    auto args = integration::ShortRunArgs(COL_CONFIG_DIR, demos_, out, domain_, 20000);
    const auto actors = std::find(args.begin(), args.end(), "--actors");
    EXPECT_NE(actors, args.end());
    if (actors != args.end()) *(actors + 1) = "1";
    return args;
  }
  // Runs xdotool on the test's display.
  int Xdo(const std::string& args) const {
    return std::system(
        ("DISPLAY=" + display_ + " timeout 20 xdotool " + args + " >/dev/null 2>&1").c_str());
  }

  int domain_ = 0;
  std::string dir_, demos_, display_;
  std::unique_ptr<dds::Participant> observer_;
  std::set<std::string> shm_before_;
};

TEST_F(InterveneWindowTest, APersonTakesControlWithTheKeysAndGivesItBack) {
  pilot::Xvfb xvfb;
  ASSERT_FALSE(xvfb.display().empty()) << "Xvfb did not start";
  display_ = xvfb.display();
  auto demos = dds::Reader<Demonstration>::Create(*observer_, dds::kDemonstrations);
  auto live = dds::Reader<ActorLive>::Create(*observer_, dds::kActorLive);
  auto stats = dds::Reader<Stats>::Create(*observer_, dds::kStats);
  ASSERT_TRUE(demos.ok() && live.ok() && stats.ok());

  const std::string out = dir_ + "/run";
  const std::vector<std::string> env = {"COL_DDS_DOMAIN=" + std::to_string(domain_)};
  ChildProcess launch(COL_LAUNCH_BIN, RunArgs(out), dir_ + "/launch.log", env);
  ASSERT_GT(launch.pid(), 0);
  std::vector<std::string> pilot_env = pilot::PilotEnv(display_);
  pilot_env.push_back(env.front());
  ChildProcess pilot(
      COL_PILOT_BIN,
      {"intervene", "--actor", "0", "--input", "keyboard", "--name", "pilot-kb", "--dds-domain",
       std::to_string(domain_), "--wait-seconds", "150", "--screenshot-dir", dir_},
      dir_ + "/pilot.log", pilot_env);
  ASSERT_GT(pilot.pid(), 0);

  std::vector<LiveStep> actor0_live;
  uint64_t from0 = 0, up_actions = 0, idle_actions = 0;
  ReplayStats first_replay, last_replay;
  bool have_replay = false;
  // Takes what the wire carried since the last call.
  auto observe = [&] {
    auto ds = demos->Take();
    ASSERT_TRUE(ds.ok());
    for (const Demonstration& dm : *ds) {
      EXPECT_EQ(dm.actor_id(), 0u);
      EXPECT_EQ(dm.source(), "human:pilot-kb");
      from0 += dm.episode().num_steps();
      for (uint32_t t = 0; t < dm.episode().num_steps(); ++t) {
        const float a0 = dm.episode().action(2 * t), a1 = dm.episode().action(2 * t + 1);
        EXPECT_EQ(a1, 0.0f) << "no side engine key was pressed";
        up_actions += a0 == 1.0f;
        idle_actions += a0 == -1.0f;
      }
    }
    auto ls = live->Take();
    ASSERT_TRUE(ls.ok());
    for (const ActorLive& m : *ls) {
      if (m.actor_id() == 0 && m.has_step()) actor0_live.push_back(m.step());
    }
    auto ss = stats->Take();
    ASSERT_TRUE(ss.ok());
    for (const Stats& s : *ss) {
      if (!s.has_replay()) continue;
      if (!have_replay) first_replay = s.replay();
      have_replay = true;
      last_replay = s.replay();
    }
  };
  // Observes the wire until the pilot's log says `text`.
  auto wait_for = [&](const std::string& text, std::chrono::seconds budget) {
    const auto until = Clock::now() + budget;
    while (Clock::now() < until && pilot.running() && launch.running()) {
      observe();
      if (PilotLog().find(text) != std::string::npos) return true;
      std::this_thread::sleep_for(20ms);
    }
    return PilotLog().find(text) != std::string::npos;
  };
  auto pause = [&](std::chrono::milliseconds d) {
    const auto until = Clock::now() + d;
    while (Clock::now() < until) {
      observe();
      std::this_thread::sleep_for(10ms);
    }
  };

  // The window opens once actor 0 streams; the pointer goes into it (without a
  // window manager the keyboard focus follows the pointer).
  ASSERT_TRUE(wait_for("in the window", 200s)) << PilotLog();
  ASSERT_EQ(Xdo("search --sync --name 'col-pilot intervene' mousemove --window %1 300 200"), 0)
      << PilotLog();
  // Its replica starts with the actor's next episode.
  ASSERT_TRUE(wait_for("the window shows col-actor/0's episode", 90s)) << PilotLog();
  pause(300ms);

  ASSERT_EQ(Xdo("key space"), 0);
  ASSERT_TRUE(wait_for("you hold col-actor/0 until you give it back", 20s)) << PilotLog();
  pause(300ms);  // idle: the main engine off
  // A screenshot while the pilot drives and the lander is in the viewport (gym's
  // lander starts at its top edge; full power takes it out of the picture).
  const auto in_view_until = Clock::now() + 5s;
  while (Clock::now() < in_view_until) {
    observe();
    if (!actor0_live.empty()) {
      const LiveStep& s = actor0_live.back();
      if (s.controller() == CONTROLLER_PILOT && s.next_obs(1) > 0.1f && s.next_obs(1) < 1.1f) break;
    }
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_EQ(Xdo("key F12"), 0);
  ASSERT_TRUE(wait_for("screenshot ", 10s)) << PilotLog();
  ASSERT_EQ(Xdo("keydown Up"), 0);
  pause(1500ms);  // the main engine on
  ASSERT_EQ(Xdo("keyup Up"), 0);
  pause(300ms);
  ASSERT_EQ(Xdo("key space"), 0);
  ASSERT_TRUE(wait_for("col-actor/0: control back to the policy after", 20s)) << PilotLog();
  pause(1500ms);  // the policy flies again, still watched
  ASSERT_EQ(Xdo("key Escape"), 0);
  ASSERT_EQ(pilot.Wait(30s), 0) << PilotLog();

  const auto until = Clock::now() + kRunDeadline;
  while (launch.running() && Clock::now() < until) pause(100ms);
  ASSERT_EQ(launch.Wait(60s), 0) << ReadFile(dir_ + "/launch.log");
  observe();
  const std::string log = PilotLog();

  // The window drew the actor's own episodes: its replica never left lockstep.
  EXPECT_EQ(log.find("differs from the streamed observation"), std::string::npos) << log;
  EXPECT_EQ(log.find("missing from the stream"), std::string::npos) << log;

  // The pilot's count, the actor's, the stream's and the replay's agree.
  const long long reported = NumberAfter(log, "col-actor/0: drove ");
  ASSERT_GT(reported, 50) << log;
  EXPECT_NE(log.find("control back to the policy after " + std::to_string(reported) +
                     " pilot steps: given back by the pilot"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("steps as keyboard"), std::string::npos) << log;
  const std::string actor_log = ReadFile(out + "/logs/col-actor-0.log");
  EXPECT_NE(actor_log.find("control back to the policy after " + std::to_string(reported) +
                           " pilot steps"),
            std::string::npos)
      << actor_log;
  int pilot_steps = 0, runs = 0, policy_after = 0;
  Controller prev = CONTROLLER_UNSPECIFIED;
  for (const LiveStep& s : actor0_live) {
    if (s.controller() == CONTROLLER_PILOT) {
      EXPECT_EQ(s.pilot(), "pilot-kb");
      ++pilot_steps;
      if (prev != CONTROLLER_PILOT) ++runs;
    } else if (pilot_steps > 0) {
      ++policy_after;
    }
    prev = s.controller();
  }
  std::printf(
      "pilot drove %lld steps (%llu with Up held, %llu idle), then watched %d policy steps; "
      "replay: %llu pilot steps in the expert buffer\n",
      reported, static_cast<unsigned long long>(up_actions),
      static_cast<unsigned long long>(idle_actions), policy_after,
      static_cast<unsigned long long>(last_replay.expert_inserts_runtime()));
  EXPECT_EQ(runs, 1) << "one takeover of actor 0";
  EXPECT_EQ(pilot_steps, reported);
  EXPECT_GE(policy_after, 20) << "actor 0 went back to its policy while still watched";
  EXPECT_EQ(from0, static_cast<uint64_t>(reported));
  ASSERT_TRUE(have_replay);
  EXPECT_LE(first_replay.expert_inserts_runtime(), from0);
  EXPECT_EQ(last_replay.expert_inserts_runtime(), static_cast<uint64_t>(reported));
  EXPECT_EQ(last_replay.expert_size(),
            first_replay.expert_size() - first_replay.expert_inserts_runtime() + from0);
  // The keys' actions: Up held for 1.5 s (75 steps at 50 steps/s), released before and after.
  EXPECT_GE(up_actions, 40u);
  EXPECT_GE(idle_actions, 10u);
  EXPECT_EQ(up_actions + idle_actions, from0);

  // The screenshot is the window's pixels: the lander's 600 x 400 viewport, the hull in it.
  auto shot = envsim::ReadPng(dir_ + "/col-pilot-1.png");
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
  std::filesystem::copy_file(dir_ + "/col-pilot-1.png", "intervene_window.png",
                             std::filesystem::copy_options::overwrite_existing);

  // The run finished and left nothing behind.
  EXPECT_NE(ReadFile(dir_ + "/launch.log").find("learner finished its budget"), std::string::npos);
  EXPECT_TRUE(ProcessesMentioning(out).empty());
  demos = Status(Cancelled("done"));
  live = Status(Cancelled("done"));
  stats = Status(Cancelled("done"));
  observer_.reset();
  RemoveUnusedPortsOfDomain(domain_, shm_before_);
  std::vector<std::string> left;
  for (const auto& f : ShmFilesOfDomain(domain_)) {
    if (!shm_before_.count(f)) left.push_back(f);
  }
  EXPECT_EQ(left, std::vector<std::string>{});
}

TEST_F(InterveneWindowTest, WithoutADisplayItSaysSoAndNamesTheFix) {
  const std::string cmd = "env -u DISPLAY -u WAYLAND_DISPLAY -u SDL_VIDEODRIVER " +
                          std::string(COL_PILOT_BIN) + " intervene --actor 0 --input keyboard " +
                          "--dds-domain " + std::to_string(domain_) + " > " + dir_ +
                          "/pilot.log 2>&1";
  const auto start = Clock::now();
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_LT(Clock::now() - start, 10s) << "said at once, not after waiting for the actor";
  const std::string log = PilotLog();
  EXPECT_NE(log.find("no display"), std::string::npos) << log;
  EXPECT_NE(log.find("xvfb-run -a col-pilot intervene"), std::string::npos) << log;
  EXPECT_NE(log.find("--input scripted"), std::string::npos) << log;
}

// The stand-in person's hands on SDL's virtual controller: presses A until it
// holds control, flies the heuristic on the state shown for kHold steps,
// presses A to give control back, watches kWatchAfter policy steps, presses Back.
class VirtualGamepadPerson {
 public:
  static constexpr uint32_t kHold = 100;
  static constexpr uint64_t kWatchAfter = 30;

  VirtualGamepadPerson()
      : expert_(envsim::MakeExpert("lunar-lander-continuous", "heuristic").value()) {}

  void Frame(const pilot::PilotView& view) {
    if (stick_ == nullptr) {  // SDL is up once the window is: plug the controller in
      const int index = SDL_JoystickAttachVirtual(
          SDL_JOYSTICK_TYPE_GAMECONTROLLER, SDL_CONTROLLER_AXIS_MAX, SDL_CONTROLLER_BUTTON_MAX, 0);
      ASSERT_GE(index, 0) << SDL_GetError();
      stick_ = SDL_JoystickOpen(index);
      ASSERT_NE(stick_, nullptr) << SDL_GetError();
    }
    ++frames_;
    const LiveStep& s = view.live->step();
    if (s.episode_id() != episode_) {
      episode_ = s.episode_id();
      expert_->Reset(s.seed());
    }
    float action[2];
    expert_->Act({s.next_obs().data(), 8}, action);
    action[0] = std::clamp(action[0], -1.0f, 1.0f);
    action[1] = std::clamp(action[1], -1.0f, 1.0f);
    // SDL's y axes point down: pushing the stick up is negative.
    SDL_JoystickSetVirtualAxis(stick_, SDL_CONTROLLER_AXIS_LEFTY,
                               static_cast<Sint16>(std::lround(-action[0] * 32767)));
    SDL_JoystickSetVirtualAxis(stick_, SDL_CONTROLLER_AXIS_LEFTX,
                               static_cast<Sint16>(std::lround(action[1] * 32767)));
    // A button pressed on one frame and released on a later one.
    int a = 0, back = 0;
    if (!view.holding && !view.released && !view.asking && frames_ % 10 == 0) a = 1;
    if (view.holding && view.hold_steps >= kHold && !gave_back_) a = 1, gave_back_ = true;
    if (view.released && view.steps_since_release >= kWatchAfter) back = frames_ % 2;
    SDL_JoystickSetVirtualButton(stick_, SDL_CONTROLLER_BUTTON_A, a);
    SDL_JoystickSetVirtualButton(stick_, SDL_CONTROLLER_BUTTON_BACK, back);
  }

 private:
  std::unique_ptr<envsim::Expert> expert_;
  SDL_Joystick* stick_ = nullptr;  // closed by SDL_Quit with the window
  uint64_t frames_ = 0;
  uint64_t episode_ = UINT64_MAX;
  bool gave_back_ = false;
};

TEST_F(InterveneWindowTest, APersonFliesWithAGameControllerAndGivesItBack) {
  pilot::Xvfb xvfb;
  ASSERT_FALSE(xvfb.display().empty()) << "Xvfb did not start";
  const std::string out = dir_ + "/run";
  ChildProcess launch(COL_LAUNCH_BIN, RunArgs(out), dir_ + "/launch.log",
                      {"COL_DDS_DOMAIN=" + std::to_string(domain_)});
  ASSERT_GT(launch.pid(), 0);

  // The wire, on a thread of its own while the pilot's frame loop has this one.
  std::mutex mu;
  std::vector<LiveStep> actor0_live;  // GUARDED_BY(mu)
  uint64_t from0 = 0;                 // GUARDED_BY(mu)
  ReplayStats last_replay;            // GUARDED_BY(mu)
  std::atomic<bool> done{false};
  std::thread wire([&] {
    auto demos = dds::Reader<Demonstration>::Create(*observer_, dds::kDemonstrations);
    auto live = dds::Reader<ActorLive>::Create(*observer_, dds::kActorLive);
    auto stats = dds::Reader<Stats>::Create(*observer_, dds::kStats);
    if (!demos.ok() || !live.ok() || !stats.ok()) return;
    while (!done.load()) {
      auto ds = demos->Take();
      auto ls = live->WaitTake(20ms);
      auto ss = stats->Take();
      std::lock_guard<std::mutex> lock(mu);
      if (ds.ok()) {
        for (const Demonstration& dm : *ds)
          from0 += dm.actor_id() == 0 ? dm.episode().num_steps() : 0;
      }
      if (ls.ok()) {
        for (const ActorLive& m : *ls) {
          if (m.actor_id() == 0 && m.has_step()) actor0_live.push_back(m.step());
        }
      }
      if (ss.ok()) {
        for (const Stats& s : *ss) {
          if (s.has_replay()) last_replay = s.replay();
        }
      }
    }
  });

  ASSERT_EQ(::setenv("DISPLAY", xvfb.display().c_str(), 1), 0);
  pilot::InterveneConfig config;
  config.actor_id = 0;
  config.input = "gamepad";
  config.name = "pilot-pad";
  config.wait_seconds = 150;
  config.screenshot_dir = dir_;
  config.dds.domain_id = domain_;
  VirtualGamepadPerson person;
  std::atomic<bool> stop{false};
  const Status flown =
      pilot::RunIntervene(config, stop, [&](const pilot::PilotView& view) { person.Frame(view); });
  ::unsetenv("DISPLAY");
  EXPECT_TRUE(flown.ok()) << flown.ToString();

  const auto until = Clock::now() + kRunDeadline;
  while (launch.running() && Clock::now() < until) std::this_thread::sleep_for(100ms);
  const int launched = launch.Wait(60s);
  done = true;
  wire.join();
  ASSERT_EQ(launched, 0) << ReadFile(dir_ + "/launch.log");

  std::lock_guard<std::mutex> lock(mu);
  auto expert = envsim::MakeExpert("lunar-lander-continuous", "heuristic");
  ASSERT_TRUE(expert.ok());
  // The person answers each state shown (a step's next_obs) with the heuristic's
  // action; the actor applies the newest answer it has when it steps. On time, step
  // i carries the answer to step i-1's next_obs; a frame late on a loaded machine,
  // it carries an older answer (and the pipeline can stay one state behind for a
  // few steps without an action being repeated). So: every pilot step carries the
  // answer to one of the last kBehind states shown, and most carry it on time.
  constexpr size_t kBehind = 4;
  std::vector<std::array<float, 2>> answers;  // per live step: the answer to its next_obs
  uint64_t pilot_steps = 0, on_time = 0, behind = 0, late = 0, policy_after = 0;
  uint64_t episode = UINT64_MAX, last_sequence = 0;
  std::vector<std::string> stray;
  for (const LiveStep& s : actor0_live) {
    if (s.controller() == CONTROLLER_PILOT) {
      EXPECT_EQ(s.pilot(), "pilot-pad");
      ++pilot_steps;
      // The actor stepped on with the previous action (the pilot's frame came late).
      late += s.action_sequence() == last_sequence;
      last_sequence = s.action_sequence();
      auto is = [&](const std::array<float, 2>& want) {
        return std::fabs(s.action(0) - want[0]) < 1e-4 && std::fabs(s.action(1) - want[1]) < 1e-4;
      };
      size_t back = 1;
      while (back <= std::min(kBehind, answers.size()) && !is(answers[answers.size() - back]))
        ++back;
      if (back == 1) {
        ++on_time;
      } else if (back <= std::min(kBehind, answers.size())) {
        ++behind;
      } else {
        stray.push_back(fmt::format("episode {} step {}: action ({}, {})", s.episode_id(), s.step(),
                                    s.action(0), s.action(1)));
      }
    } else if (pilot_steps > 0) {
      ++policy_after;
    }
    if (s.episode_id() != episode) episode = s.episode_id(), (*expert)->Reset(s.seed());
    float want[2];
    (*expert)->Act({s.next_obs().data(), 8}, want);
    answers.push_back({std::clamp(want[0], -1.0f, 1.0f), std::clamp(want[1], -1.0f, 1.0f)});
  }
  std::printf(
      "pilot drove %llu steps with the virtual controller: %llu carried the heuristic's answer "
      "to the state before through the sticks, %llu an older one (%llu late actions); then %llu "
      "policy steps; replay: %llu pilot steps in the expert buffer\n",
      static_cast<unsigned long long>(pilot_steps), static_cast<unsigned long long>(on_time),
      static_cast<unsigned long long>(behind), static_cast<unsigned long long>(late),
      static_cast<unsigned long long>(policy_after),
      static_cast<unsigned long long>(last_replay.expert_inserts_runtime()));
  // A gives control back at kHold steps; the steps the actor took before the
  // release arrived are the pilot's too (a frame or two).
  EXPECT_GE(pilot_steps, VirtualGamepadPerson::kHold);
  EXPECT_LE(pilot_steps, VirtualGamepadPerson::kHold + 10);
  // The sticks carried the heuristic's actions for states shown, and mostly on time.
  EXPECT_TRUE(stray.empty()) << stray.size() << " pilot steps carry no answer to the last "
                             << kBehind << " states, the first: " << stray.front();
  EXPECT_LE(late, pilot_steps / 4) << "the pilot's frames were late most of the time";
  EXPECT_GE(on_time, pilot_steps * 3 / 4) << "the pilot's answers were behind most of the time";
  EXPECT_GE(policy_after, VirtualGamepadPerson::kWatchAfter);
  EXPECT_EQ(from0, pilot_steps);
  EXPECT_EQ(last_replay.expert_inserts_runtime(), pilot_steps);
  const std::string actor_log = ReadFile(out + "/logs/col-actor-0.log");
  EXPECT_NE(actor_log.find("control back to the policy after " + std::to_string(pilot_steps) +
                           " pilot steps"),
            std::string::npos)
      << actor_log;
  EXPECT_NE(ReadFile(dir_ + "/launch.log").find("learner finished its budget"), std::string::npos);
  EXPECT_TRUE(ProcessesMentioning(out).empty());
}

// A pilot's frame loop stalls past the actor's pilot timeout (a window being
// dragged, a loaded machine): the actor stops streaming to it; the pilot notices
// the silence, asks to watch again, and the stream comes back.
TEST_F(InterveneWindowTest, AStalledPilotGetsItsWatchBack) {
  pilot::Xvfb xvfb;
  ASSERT_FALSE(xvfb.display().empty()) << "Xvfb did not start";
  const std::string out = dir_ + "/run";
  ChildProcess launch(COL_LAUNCH_BIN, RunArgs(out), dir_ + "/launch.log",
                      {"COL_DDS_DOMAIN=" + std::to_string(domain_)});
  ASSERT_GT(launch.pid(), 0);
  ASSERT_EQ(::setenv("DISPLAY", xvfb.display().c_str(), 1), 0);
  pilot::InterveneConfig config;
  config.actor_id = 0;
  config.input = "gamepad";
  config.name = "pilot-stall";
  config.wait_seconds = 150;
  config.dds.domain_id = domain_;
  SDL_Joystick* stick = nullptr;  // closed by SDL_Quit with the window
  uint64_t at_stall = 0, after_stall = 0;
  Clock::time_point stalled_at;
  std::atomic<bool> stop{false};
  const Status flown = pilot::RunIntervene(config, stop, [&](const pilot::PilotView& view) {
    if (stick == nullptr) {
      stick = SDL_JoystickOpen(SDL_JoystickAttachVirtual(
          SDL_JOYSTICK_TYPE_GAMECONTROLLER, SDL_CONTROLLER_AXIS_MAX, SDL_CONTROLLER_BUTTON_MAX, 0));
      ASSERT_NE(stick, nullptr) << SDL_GetError();
    }
    if (at_stall == 0 && view.watched_steps >= 20) {
      at_stall = view.watched_steps;
      std::this_thread::sleep_for(900ms);  // the actor's timeout is 500 ms
      stalled_at = Clock::now();
    }
    if (at_stall > 0) after_stall = view.watched_steps - at_stall;
    // Back (pressed every other frame) once the stream has been back a second, or
    // after 20 s without it.
    const bool leave = at_stall > 0 && (after_stall >= 50 || Clock::now() - stalled_at > 20s);
    SDL_JoystickSetVirtualButton(stick, SDL_CONTROLLER_BUTTON_BACK,
                                 leave ? view.watched_steps % 2 : 0);
    if (leave && Clock::now() - stalled_at > 25s) stop = true;  // Back not seen: end it anyway
  });
  ::unsetenv("DISPLAY");
  EXPECT_TRUE(flown.ok()) << flown.ToString();
  EXPECT_GE(after_stall, 50u) << "the stream did not come back after the stall";

  const auto until = Clock::now() + kRunDeadline;
  while (launch.running() && Clock::now() < until) std::this_thread::sleep_for(100ms);
  ASSERT_EQ(launch.Wait(60s), 0) << ReadFile(dir_ + "/launch.log");
  // The actor did stop streaming to the stalled pilot, and started again.
  const std::string actor_log = ReadFile(out + "/logs/col-actor-0.log");
  size_t watched = 0;
  for (size_t at = actor_log.find("watched by a pilot"); at != std::string::npos;
       at = actor_log.find("watched by a pilot", at + 1)) {
    ++watched;
  }
  EXPECT_NE(actor_log.find("no pilot watching: back to full speed"), std::string::npos)
      << actor_log;
  EXPECT_GE(watched, 2u) << actor_log;
}

}  // namespace
}  // namespace col
