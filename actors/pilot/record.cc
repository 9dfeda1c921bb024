#include "actors/pilot/record.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <thread>
#include <vector>

#include "actors/pilot/controls.h"
#include "actors/pilot/window.h"
#include "envsim/demo_file.h"
#include "envsim/environment.h"
#include "envsim/lunar_lander.h"
#include "envsim/quadrotor.h"
#include "envsim/render/image_file.h"
#include "envsim/render/renderer.h"
#include "idl/base/main_runner.h"

namespace col::pilot {
namespace {

using Clock = std::chrono::steady_clock;

// One recording session: the episode in flight, the kept ones and the file.
class Session {
 public:
  Session(const RecordConfig& config, std::unique_ptr<envsim::Environment> env,
          std::unique_ptr<envsim::Renderer> renderer, std::unique_ptr<PilotWindow> window,
          ControlScheme scheme, const std::atomic<bool>& stop, const FrameHook& hook)
      : c_(config),
        env_(std::move(env)),
        renderer_(std::move(renderer)),
        window_(std::move(window)),
        scheme_(scheme),
        stop_(stop),
        hook_(hook),
        spec_(env_->spec()),
        obs_(spec_.obs_dim),
        next_obs_(spec_.obs_dim),
        action_(spec_.action_dim),
        next_seed_(config.seed) {}

  Status Run();

 private:
  void Begin(uint64_t seed);
  void StepOnce();
  // Handles one command; sets *done when the session is over.
  Status Handle(Command command, bool* done);
  void DropLastKept(const char* why);
  Status WriteFile();
  std::string Device() const;
  std::string Note() const;

  const RecordConfig& c_;
  std::unique_ptr<envsim::Environment> env_;
  std::unique_ptr<envsim::Renderer> renderer_;
  std::unique_ptr<PilotWindow> window_;
  const ControlScheme scheme_;
  const std::atomic<bool>& stop_;
  const FrameHook& hook_;
  const EnvironmentSpec spec_;

  RecordPhase phase_ = RecordPhase::kReady;
  std::vector<float> obs_, next_obs_, action_;
  uint64_t next_seed_;
  DemoEpisode flying_;  // the episode in flight (or just ended)
  envsim::HeadsUp hud_;
  EndReason end_ = END_UNSPECIFIED;
  PilotControls input_;
  std::vector<DemoEpisode> kept_;
  bool last_kept_is_flying_ = false;  // kept_.back() is the episode that just ended
  std::string device_seen_;           // the controller flown with, for the header
  int screenshots_ = 0;
  int attempts_ = 0;
};

void Session::Begin(uint64_t seed) {
  env_->Reset(seed, obs_);
  flying_ = DemoEpisode();
  flying_.set_seed(seed);
  hud_ = envsim::HeadsUp();
  end_ = END_UNSPECIFIED;
  phase_ = RecordPhase::kReady;
  last_kept_is_flying_ = false;
  ++attempts_;
}

void Session::StepOnce() {
  if (c_.input == "gamepad") {
    GamepadAction(scheme_, input_.sticks, action_);
    if (input_.controller) device_seen_ = window_->controller_name();
  } else {
    KeyboardAction(scheme_, input_.keys, action_);
  }
  for (int i = 0; i < spec_.action_dim; ++i) {
    action_[i] = std::clamp(action_[i], spec_.action_low[i], spec_.action_high[i]);
  }
  for (float v : obs_) flying_.add_obs(v);
  const envsim::StepResult r = env_->Step(action_, next_obs_);
  for (float v : action_) flying_.add_action(v);
  flying_.add_reward(r.reward);
  for (float v : next_obs_) flying_.add_next_obs(v);
  flying_.add_terminal(r.terminated);
  flying_.add_truncated(r.truncated);
  flying_.set_num_steps(flying_.num_steps() + 1);
  hud_.step += 1;
  hud_.episode_return += r.reward;
  hud_.action = action_;
  std::swap(obs_, next_obs_);
  if (!r.terminated && !r.truncated) return;
  end_ = r.end;
  flying_.set_end(r.end);
  flying_.set_episode_return(hud_.episode_return);
  phase_ = RecordPhase::kEnded;
  kept_.push_back(flying_);
  last_kept_is_flying_ = true;
  std::printf(
      "episode %zu/%d (seed %llu): return %.2f, %lld steps, %s; kept (Backspace discards it)\n",
      kept_.size(), c_.episodes, static_cast<unsigned long long>(flying_.seed()),
      hud_.episode_return, static_cast<long long>(hud_.step), envsim::EndReasonName(r.end));
  std::fflush(stdout);
}

void Session::DropLastKept(const char* why) {
  if (!last_kept_is_flying_) return;
  kept_.pop_back();
  last_kept_is_flying_ = false;
  std::printf("episode (seed %llu) %s\n", static_cast<unsigned long long>(flying_.seed()), why);
  std::fflush(stdout);
}

Status Session::Handle(Command command, bool* done) {
  switch (command) {
    case Command::kStart:
      if (phase_ == RecordPhase::kReady || phase_ == RecordPhase::kPaused) {
        phase_ = RecordPhase::kFlying;
      } else if (phase_ == RecordPhase::kFlying) {
        phase_ = RecordPhase::kPaused;
      } else {  // kEnded: keep it and go on
        COL_RETURN_IF_ERROR(WriteFile());
        if (static_cast<int>(kept_.size()) >= c_.episodes) {
          *done = true;
          return Status::Ok();
        }
        Begin(next_seed_++);
      }
      return Status::Ok();
    case Command::kPause:
      if (phase_ == RecordPhase::kFlying) {
        phase_ = RecordPhase::kPaused;
      } else if (phase_ == RecordPhase::kPaused) {
        phase_ = RecordPhase::kFlying;
      }
      return Status::Ok();
    case Command::kRestart:
      if (phase_ == RecordPhase::kEnded) {
        DropLastKept("dropped: flying it again");
      } else if (hud_.step > 0) {
        std::printf("episode (seed %llu) restarted after %lld steps\n",
                    static_cast<unsigned long long>(flying_.seed()),
                    static_cast<long long>(hud_.step));
      }
      Begin(flying_.seed());
      return Status::Ok();
    case Command::kDiscard:
      if (phase_ == RecordPhase::kEnded) {
        DropLastKept("discarded");
        COL_RETURN_IF_ERROR(WriteFile());
      } else {
        std::printf("episode (seed %llu) discarded after %lld steps\n",
                    static_cast<unsigned long long>(flying_.seed()),
                    static_cast<long long>(hud_.step));
      }
      std::fflush(stdout);
      Begin(next_seed_++);
      return Status::Ok();
    case Command::kQuit:
      *done = true;
      return Status::Ok();
    case Command::kScreenshot: {
      COL_ASSIGN_OR_RETURN(const envsim::Image shot, window_->Screenshot());
      const std::string path = (std::filesystem::path(c_.screenshot_dir) /
                                ("col-pilot-" + std::to_string(++screenshots_) + ".png"))
                                   .string();
      COL_RETURN_IF_ERROR(envsim::WritePng(shot, path));
      std::printf("screenshot %s\n", path.c_str());
      std::fflush(stdout);
      return Status::Ok();
    }
  }
  return Status::Ok();
}

std::string Session::Device() const {
  if (c_.input != "gamepad") return "keyboard";
  return "gamepad: " + (device_seen_.empty() ? std::string("none connected") : device_seen_);
}

std::string Session::Note() const {
  switch (phase_) {
    case RecordPhase::kReady:
      return "seed " + std::to_string(flying_.seed()) + ": Space/A to start";
    case RecordPhase::kPaused:
      return "paused";
    case RecordPhase::kEnded:
      return std::string(envsim::EndReasonName(end_)) +
             (static_cast<int>(kept_.size()) >= c_.episodes ? ": Space finish" : ": Space next") +
             ", Bksp discard";
    case RecordPhase::kFlying:
      break;
  }
  return std::to_string(kept_.size()) + "/" + std::to_string(c_.episodes) + " kept";
}

Status Session::WriteFile() {
  if (kept_.empty()) return Status::Ok();
  DemoFileHeader header;
  *header.mutable_env() = spec_.ToProto();
  header.set_source(DEMO_SOURCE_HUMAN);
  header.set_expert("human");
  header.set_input_device(Device());
  for (const DemoEpisode& e : kept_) header.add_seeds(e.seed());
  header.set_col_version(COL_VERSION);
  header.set_created_time(static_cast<double>(std::time(nullptr)));
  header.set_note("col-pilot record --env " + c_.env + " --input " + c_.input);
  return envsim::WriteDemoFile(c_.out, header, kept_);
}

Status Session::Run() {
  std::printf("col-pilot record: %s, %d episodes to %s with the %s\n  %s\n", spec_.name.c_str(),
              c_.episodes, c_.out.c_str(), c_.input.c_str(),
              HelpLine(scheme_, c_.input == "gamepad").c_str());
  if (c_.input == "gamepad" && window_->controller_name().empty()) {
    std::printf(
        "  no game controller connected yet: plug one in (the keyboard's commands still work)\n");
  }
  std::fflush(stdout);
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(1.0 / renderer_->frames_per_second()));
  Begin(next_seed_++);
  envsim::Image frame;
  Clock::time_point next = Clock::now();
  bool done = false;
  while (!done) {
    if (stop_.load()) {
      COL_RETURN_IF_ERROR(WriteFile());
      return Cancelled("stopped by a signal with " + std::to_string(kept_.size()) +
                       " episodes kept" + (kept_.empty() ? "" : " (written to " + c_.out + ")"));
    }
    if (hook_) hook_(obs_, phase_);
    input_ = window_->Poll();
    for (const Command command : input_.commands) {
      COL_RETURN_IF_ERROR(Handle(command, &done));
      if (done) break;
    }
    if (done) break;
    if (phase_ == RecordPhase::kFlying) StepOnce();
    hud_.note = Note();
    COL_RETURN_IF_ERROR(renderer_->Render(*env_, hud_, &frame));
    COL_RETURN_IF_ERROR(window_->Show(frame));
    next += period;
    const Clock::time_point now = Clock::now();
    if (now > next + period) next = now;  // fell behind (a stall): do not race to catch up
    std::this_thread::sleep_until(next);
  }
  COL_RETURN_IF_ERROR(WriteFile());
  if (kept_.empty()) {
    std::printf("no episode kept: nothing written to %s\n", c_.out.c_str());
    return Status::Ok();
  }
  double total = 0;
  int64_t steps = 0;
  for (const DemoEpisode& e : kept_) total += e.episode_return(), steps += e.num_steps();
  std::printf("wrote %zu episodes (human, %s), %lld steps, mean return %.3f to %s\n", kept_.size(),
              Device().c_str(), static_cast<long long>(steps), total / kept_.size(),
              c_.out.c_str());
  return Status::Ok();
}

}  // namespace

CLI::App* AddRecordCommand(CLI::App& app, RecordConfig* config) {
  CLI::App* record =
      app.add_subcommand("record", "fly an environment in a window and record demonstrations");
  record->add_option("--env", config->env, "environment name or gym id")->required();
  record->add_option("--episodes", config->episodes, "episodes to keep")
      ->check(CLI::PositiveNumber);
  record->add_option("--out", config->out, "demonstration file")->required();
  record->add_option("--input", config->input, "keyboard | gamepad")
      ->check(CLI::IsMember({"keyboard", "gamepad"}));
  record->add_option("--seed", config->seed, "the first episode's seed");
  record->add_option("--screenshot-dir", config->screenshot_dir,
                     "where F12 writes col-pilot-<n>.png");
  return record;
}

Status RunRecord(const RecordConfig& config, const std::atomic<bool>& stop, const FrameHook& hook) {
  COL_ASSIGN_OR_RETURN(std::unique_ptr<envsim::Environment> env,
                       FlagValueError(envsim::MakeEnvironment(config.env)));
  COL_ASSIGN_OR_RETURN(const ControlScheme scheme, ControlSchemeFor(env->spec().name));
  COL_ASSIGN_OR_RETURN(std::unique_ptr<envsim::Renderer> renderer,
                       FlagValueError(envsim::MakeRenderer(env->spec().name)));
  const std::filesystem::path parent = std::filesystem::path(config.out).parent_path();
  std::error_code ec;
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  if (ec)
    return Unavailable("--out " + config.out + ": cannot create " + parent.string() + ": " +
                       ec.message());
  COL_ASSIGN_OR_RETURN(std::unique_ptr<PilotWindow> window,
                       PilotWindow::Open("col-pilot record: " + env->spec().name, renderer->width(),
                                         renderer->height()));
  Session session(config, std::move(env), std::move(renderer), std::move(window), scheme, stop,
                  hook);
  return session.Run();
}

}  // namespace col::pilot
