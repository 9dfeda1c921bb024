#include "actors/pilot/window_input.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>

#include "envsim/render/image_file.h"
#include "envsim/render/lunar_lander_renderer.h"

namespace col::pilot {

Result<std::unique_ptr<PilotWindow>> WindowInput::OpenWindow(const std::string& actor) {
  COL_ASSIGN_OR_RETURN(
      auto window, PilotWindow::Open("col-pilot intervene: " + actor, envsim::kLanderViewportWidth,
                                     envsim::kLanderViewportHeight, "col-pilot intervene",
                                     "fly it without a window with `--input "
                                     "scripted`"));
  const envsim::Image dark{envsim::kLanderViewportWidth, envsim::kLanderViewportHeight,
                           std::vector<uint8_t>(static_cast<size_t>(envsim::kLanderViewportWidth) *
                                                    envsim::kLanderViewportHeight * 3,
                                                40)};
  COL_RETURN_IF_ERROR(window->Show(dark));
  return window;
}

Result<std::unique_ptr<WindowInput>> WindowInput::Create(const EnvSpec& env,
                                                         const std::string& actor,
                                                         const WindowInputConfig& config,
                                                         std::unique_ptr<PilotWindow> window) {
  COL_ASSIGN_OR_RETURN(EnvironmentSpec spec, EnvironmentSpec::FromProto(env));
  COL_ASSIGN_OR_RETURN(const ControlScheme scheme, ControlSchemeFor(spec.name));
  COL_ASSIGN_OR_RETURN(auto replica, LiveReplica::Create(spec.name));
  if (replica->env().spec().obs_dim != spec.obs_dim ||
      replica->env().spec().action_dim != spec.action_dim) {
    return InvalidArgument(fmt::format(
        "{} acts in {} with obs_dim {} and action_dim {}; this col-pilot's {} has {} and {}", actor,
        spec.name, spec.obs_dim, spec.action_dim, spec.name, replica->env().spec().obs_dim,
        replica->env().spec().action_dim));
  }
  COL_ASSIGN_OR_RETURN(auto renderer, envsim::MakeRenderer(spec.name));
  window->Resize(renderer->width(), renderer->height());
  return std::unique_ptr<WindowInput>(new WindowInput(config, actor, std::move(spec), scheme,
                                                      std::move(replica), std::move(renderer),
                                                      std::move(window)));
}

WindowInput::WindowInput(const WindowInputConfig& config, const std::string& actor,
                         EnvironmentSpec spec, ControlScheme scheme,
                         std::unique_ptr<LiveReplica> replica,
                         std::unique_ptr<envsim::Renderer> renderer,
                         std::unique_ptr<PilotWindow> window)
    : config_(config),
      actor_(actor),
      spec_(std::move(spec)),
      scheme_(scheme),
      replica_(std::move(replica)),
      renderer_(std::move(renderer)),
      window_(std::move(window)) {
  const bool pad = config_.device == "gamepad";
  spdlog::info("{} in the window: {}", actor_, InterveneHelpLine(scheme_, pad));
  if (pad && window_->controller_name().empty()) {
    spdlog::info("no game controller connected yet: plug one in (the keyboard's keys still work)");
  }
  // Until the first episode start arrives there is no state to draw: a dark frame.
  frame_ = envsim::Image{
      renderer_->width(), renderer_->height(),
      std::vector<uint8_t>(static_cast<size_t>(renderer_->width()) * renderer_->height() * 3, 40)};
}

std::string WindowInput::device() const {
  if (config_.device != "gamepad") return "keyboard";
  return "gamepad: " + (device_seen_.empty() ? std::string("none connected") : device_seen_);
}

void WindowInput::Observe(const ActorLive& live) {
  const LiveStep& s = live.step();
  switch (replica_->Observe(s)) {
    case LiveReplica::Event::kJoinedMidEpisode:
      spdlog::info(
          "joined {} at step {} of its episode {}: the window draws its state from the next "
          "episode on (the replica starts at an episode's reset)",
          actor_, s.step(), s.episode_id());
      break;
    case LiveReplica::Event::kLostStep:
      spdlog::warn(
          "{}: step {} of episode {} is missing from the stream; the window waits for the next "
          "episode",
          actor_, replica_->step(), replica_->episode_id());
      break;
    case LiveReplica::Event::kDiverged:
      ++diverged_episodes_;
      if (!told_diverged_) {
        told_diverged_ = true;
        spdlog::warn(
            "{}: the window's replica of episode {} differs from the streamed observation at "
            "step {} (by {:.3g}); the window still draws it, marked 'replica off', until the "
            "next episode",
            actor_, s.episode_id(), s.step(), replica_->max_error());
      }
      break;
    case LiveReplica::Event::kEpisodeStarted:
      if (note_.rfind("nothing to fly by", 0) == 0) note_.clear();
      if (!announced_) {
        announced_ = true;
        spdlog::info("the window shows {}'s episode {} from its start", actor_, s.episode_id());
      }
      break;
    case LiveReplica::Event::kStepped:
    case LiveReplica::Event::kWaiting:
      break;
  }
  hud_.step = static_cast<int64_t>(s.step()) + 1;
  hud_.episode_return = s.episode_return();
  hud_.action.assign(s.action().begin(), s.action().end());
  drawn_by_ = s.controller();
}

Status WindowInput::Screenshot() {
  COL_ASSIGN_OR_RETURN(const envsim::Image shot, window_->Screenshot());
  const std::string path = (std::filesystem::path(config_.screenshot_dir) /
                            ("col-pilot-" + std::to_string(++screenshots_) + ".png"))
                               .string();
  COL_RETURN_IF_ERROR(envsim::WritePng(shot, path));
  spdlog::info("screenshot {}", path);
  return Status::Ok();
}

Status WindowInput::Draw(const PilotView& view) {
  const bool pad = config_.device == "gamepad";
  const char* toggle = pad ? "A" : "Space";
  std::string who;
  if (view.holding) {
    who = fmt::format("YOU drive ({})  {} gives back", view.hold_steps, toggle);
  } else if (view.asking) {
    who = "taking control...";
  } else if (drawn_by_ == CONTROLLER_PILOT) {
    who = "pilot " + view.live->holder() + " drives";
  } else {
    who = fmt::format("policy drives  {} takes control", toggle);
  }
  hud_.note = who;
  if (replica_->drawable() && replica_->diverged()) hud_.note += "  replica off";
  if (!note_.empty()) hud_.note += "  " + note_;
  if (replica_->drawable()) COL_RETURN_IF_ERROR(renderer_->Render(replica_->env(), hud_, &frame_));
  const std::string title =
      fmt::format("col-pilot intervene: {} ({}): {}", actor_, spec_.name,
                  replica_->drawable() ? who : "waiting for its next episode to draw it");
  if (title != title_) {
    title_ = title;
    window_->SetTitle(title_);
  }
  return window_->Show(frame_);
}

PilotIntent WindowInput::Frame(const PilotView& view, std::span<float> action) {
  const PilotControls in = window_->Poll();
  PilotIntent intent;
  if (!view.refusal.empty()) note_ = "refused: " + view.refusal;
  for (const Command command : in.commands) {
    switch (command) {
      case Command::kStart:
        if (view.holding) {
          intent.give_back = true;
        } else if (!replica_->drawable()) {
          note_ = "nothing to fly by until its next episode";
          spdlog::info("{}: nothing to fly by until its next episode starts in the window", actor_);
        } else {
          intent.take_control = true;
          note_.clear();
        }
        break;
      case Command::kQuit:
        intent.quit = true;
        break;
      case Command::kScreenshot:
        if (const Status s = Screenshot(); !s.ok()) spdlog::warn("screenshot: {}", s.ToString());
        break;
      case Command::kPause:
      case Command::kRestart:
      case Command::kDiscard:
        break;  // an episode of a run is not the pilot's to pause or restart
    }
  }
  if (config_.device == "gamepad") {
    GamepadAction(scheme_, in.sticks, action);
    if (in.controller) device_seen_ = window_->controller_name();
  } else {
    KeyboardAction(scheme_, in.keys, action);
  }
  for (size_t i = 0; i < action.size(); ++i) {
    action[i] = std::clamp(action[i], spec_.action_low[i], spec_.action_high[i]);
  }
  if (const Status s = Draw(view); !s.ok()) {
    spdlog::error("the pilot's window: {}", s.ToString());
    intent.quit = true;
  }
  if (intent.quit && diverged_episodes_ > 0) {
    spdlog::warn("{}: the replica differed from the stream in {} episodes", actor_,
                 diverged_episodes_);
  }
  return intent;
}

}  // namespace col::pilot
