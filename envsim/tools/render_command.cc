// col-env render: one episode of a policy, drawn. --out FILE.png writes frame N
// (the last by default), FILE.gif the whole episode as an animated GIF at the
// environment's real frame rate, DIR/ every frame as DIR/frame_000000.png ...
// Frame 0 is the state after Reset; frame k the state after step k.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "envsim/environment.h"
#include "envsim/expert.h"
#include "envsim/render/image_file.h"
#include "envsim/render/renderer.h"
#include "envsim/tools/command.h"
#include "idl/base/main_runner.h"
#include "idl/core/policy.h"

namespace col::envsim {
namespace {

struct RenderOptions {
  std::string env = "lunar-lander-continuous";  // registry name or gym id
  std::string policy =
      "heuristic";     // heuristic | random | zero | constant:A,B | checkpoint:RUN_DIR
  uint64_t seed = 0;   // the episode's seed
  int64_t frame = -1;  // the frame a .png gets; -1: the last
  std::string out;     // FILE.png, FILE.gif or DIR/
};

enum class Output { kPng, kGif, kFrames };

// A learned policy acting as col-env's experts do.
class PolicyExpert final : public Expert {
 public:
  explicit PolicyExpert(std::unique_ptr<Policy> policy) : policy_(std::move(policy)) {}
  void Reset(uint64_t) override {}
  void Act(std::span<const float> obs, std::span<float> action) override {
    policy_->Act(obs, action);
  }

 private:
  std::unique_ptr<Policy> policy_;
};

Result<Output> OutputKind(const std::string& out) {
  const std::filesystem::path p(out);
  if (!out.empty() && (out.back() == '/' || std::filesystem::is_directory(p)))
    return Output::kFrames;
  if (p.extension() == ".png") return Output::kPng;
  if (p.extension() == ".gif") return Output::kGif;
  return InvalidArgument("--out '" + out + "': expected FILE.png, FILE.gif or a folder DIR/");
}

std::string FramePath(const std::string& dir, int64_t frame) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06lld.png", static_cast<long long>(frame));
  return (std::filesystem::path(dir) / name).string();
}

Status RunRender(const RenderOptions& o, const CheckpointPolicyLoader& load_checkpoint) {
  COL_ASSIGN_OR_RETURN(const Output kind, OutputKind(o.out));
  if (o.frame < -1) return InvalidArgument("--frame " + std::to_string(o.frame) + " must be >= 0");
  if (o.frame >= 0 && kind != Output::kPng) {
    return InvalidArgument("--frame picks the frame of a .png; --out " + o.out +
                           " gets every frame");
  }
  COL_ASSIGN_OR_RETURN(std::unique_ptr<Environment> env, FlagValueError(MakeEnvironment(o.env)));
  const EnvironmentSpec spec = env->spec();
  COL_ASSIGN_OR_RETURN(std::unique_ptr<Renderer> renderer, FlagValueError(MakeRenderer(spec.name)));
  std::unique_ptr<Expert> policy;
  if (o.policy.starts_with("checkpoint:")) {
    const std::string run_dir = o.policy.substr(11);
    if (run_dir.empty()) return InvalidArgument("--policy checkpoint:RUN_DIR needs the run folder");
    Result<std::unique_ptr<Policy>> learned = load_checkpoint(run_dir, spec);
    if (!learned.ok()) return FlagValueError(learned.status().WithContext("--policy " + o.policy));
    policy = std::make_unique<PolicyExpert>(std::move(learned).value());
  } else {
    COL_ASSIGN_OR_RETURN(policy, MakeScriptedPolicy(o.policy, spec, ExpertQuality{}));
  }

  std::unique_ptr<GifWriter> gif;
  if (kind == Output::kFrames) {
    std::error_code ec;
    std::filesystem::create_directories(o.out, ec);
    if (ec) return Unavailable("--out " + o.out + ": cannot create the folder: " + ec.message());
  } else {
    COL_RETURN_IF_ERROR(CreateParentDirs(o.out));
  }
  if (kind == Output::kGif) {
    COL_ASSIGN_OR_RETURN(gif, GifWriter::Open(o.out, renderer->width(), renderer->height(),
                                              renderer->frames_per_second()));
  }

  std::vector<float> obs(spec.obs_dim), action(spec.action_dim);
  env->Reset(o.seed, obs);
  policy->Reset(o.seed);
  HeadsUp hud;
  Image image;
  bool have_png_frame = false;
  // Draws the current state if this output wants frame `hud.step`.
  const auto emit = [&](bool last) -> Status {
    if (kind == Output::kPng) {
      if (!(hud.step == o.frame || (o.frame < 0 && last))) return Status::Ok();
      have_png_frame = true;
    }
    COL_RETURN_IF_ERROR(renderer->Render(*env, hud, &image));
    switch (kind) {
      case Output::kPng:
        return WritePng(image, o.out);
      case Output::kGif:
        return gif->Add(image);
      case Output::kFrames:
        return WritePng(image, FramePath(o.out, hud.step));
    }
    return Status::Ok();
  };
  COL_RETURN_IF_ERROR(emit(false));
  StepResult r;
  do {
    policy->Act(obs, action);
    for (int i = 0; i < spec.action_dim; ++i) {
      action[i] = std::clamp(action[i], spec.action_low[i], spec.action_high[i]);
    }
    r = env->Step(action, obs);
    hud.step += 1;
    hud.episode_return += r.reward;
    hud.action = action;
    const bool last = r.terminated || r.truncated;
    if (last) hud.note = EndReasonName(r.end);
    COL_RETURN_IF_ERROR(emit(last));
  } while (!r.terminated && !r.truncated);
  if (gif) COL_RETURN_IF_ERROR(gif->Close());
  if (kind == Output::kPng && !have_png_frame) {
    return InvalidArgument("--frame " + std::to_string(o.frame) + ": the episode (seed " +
                           std::to_string(o.seed) + ") has frames 0-" + std::to_string(hud.step) +
                           " (it ended " + EndReasonName(r.end) + ")");
  }
  std::printf("env=%s policy=%s seed=%llu return=%.3f length=%lld end=%s out=%s\n",
              spec.name.c_str(), o.policy.c_str(), static_cast<unsigned long long>(o.seed),
              hud.episode_return, static_cast<long long>(hud.step), EndReasonName(r.end),
              o.out.c_str());
  return Status::Ok();
}

}  // namespace

Command AddRenderCommand(CLI::App& app, CheckpointPolicyLoader load_checkpoint) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* render = app.add_subcommand("render", "draw one episode of a policy to PNG or GIF");
  render->add_option("--env", o->env, "environment name or gym id")->required();
  render->add_option("--policy", o->policy,
                     "heuristic | random | zero | constant:A,B | checkpoint:RUN_DIR");
  render->add_option("--seed", o->seed, "the episode's seed");
  render->add_option("--frame", o->frame,
                     "with FILE.png: the frame to draw (0: after reset; default the last)");
  render
      ->add_option("--out", o->out,
                   "FILE.png (one frame), FILE.gif (the episode) or DIR/ (every frame)")
      ->required();
  return {render, [o, load = std::move(load_checkpoint)] { return RunRender(*o, load); }};
}

}  // namespace col::envsim
