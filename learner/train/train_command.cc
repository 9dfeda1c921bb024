#include "learner/train/train_command.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <CLI/CLI.hpp>
#include <type_traits>

#include "idl/base/log.h"
#include "idl/base/toml_config.h"

namespace col::learner {

struct TrainFlags::Binding {
  // Which variants a key belongs to: every run, the CoL family, or DAPG.
  enum class Family { kRun, kCoL, kDapg };
  Family family = Family::kRun;
  std::string key;
  std::string help;
  CLI::Option* option = nullptr;
  std::function<void(const CoLConfig&)> fallback;  // applies the variant default when unset
  std::function<std::string()> value;              // the TOML value
};

namespace {

// A TOML basic string: quotes, backslashes and control characters escaped, so a
// demos path or env name holding them loads back as written (toml_config_fuzz
// found an env name with backslashes written back unescaped: it did not load).
std::string Toml(const std::string& v) {
  std::string out = "\"";
  for (const char ch : v) {
    const auto u = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\f':
        out += "\\f";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (u < 0x20 || u == 0x7f) {
          out += fmt::format("\\u{:04X}", u);
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}
std::string Toml(bool v) { return v ? "true" : "false"; }
std::string Toml(const std::vector<int>& v) { return fmt::format("[{}]", fmt::join(v, ", ")); }
template <typename T>
std::string Toml(const T& v) {
  return fmt::format("{}", v);
}

std::string FlagNames(const std::string& key) {
  std::string dashed = key;
  for (char& ch : dashed) {
    if (ch == '_') ch = '-';
  }
  return dashed == key ? "--" + key : "--" + dashed + ",--" + key;
}

Result<PhaseLoss> ParsePhaseLoss(const std::string& field, const std::string& v) {
  for (PhaseLoss p : {PhaseLoss::kNone, PhaseLoss::kBc, PhaseLoss::kActorCritic}) {
    if (v == PhaseLossName(p)) return p;
  }
  return InvalidArgument(fmt::format("{}: '{}' is not one of {}, {}, {}", field, v,
                                     PhaseLossName(PhaseLoss::kNone), PhaseLossName(PhaseLoss::kBc),
                                     PhaseLossName(PhaseLoss::kActorCritic)));
}

Result<CriticActionJoin> ParseJoin(const std::string& v) {
  for (CriticActionJoin j : {CriticActionJoin::kInput, CriticActionJoin::kAfterFirstHidden}) {
    if (v == CriticActionJoinName(j)) return j;
  }
  return InvalidArgument(fmt::format("critic_action_join: '{}' is not one of {}, {}", v,
                                     CriticActionJoinName(CriticActionJoin::kInput),
                                     CriticActionJoinName(CriticActionJoin::kAfterFirstHidden)));
}

}  // namespace

template <typename T>
void TrainFlags::Bind(const std::string& key, T* target, const std::string& help) {
  auto b = std::make_unique<Binding>();
  b->key = key;
  b->help = help;
  if constexpr (std::is_same_v<T, bool>) {
    b->option = app_->add_flag(FlagNames(key), *target, help);
  } else {
    b->option = app_->add_option(FlagNames(key), *target, help)->capture_default_str();
  }
  b->value = [target] { return Toml(*target); };
  bindings_.push_back(std::move(b));
}

template <typename T>
void TrainFlags::BindLearner(const std::string& key, T CoLConfig::*member,
                             const std::string& help) {
  T* target = &(config_->learner.*member);
  Bind(key, target, help);
  bindings_.back()->family = Binding::Family::kCoL;
  CLI::Option* opt = bindings_.back()->option;
  bindings_.back()->fallback = [opt, target, member](const CoLConfig& variant) {
    if (opt->count() == 0) *target = variant.*member;
  };
}

template <typename T>
void TrainFlags::BindDapg(const std::string& key, T DapgConfig::*member, const std::string& help) {
  Bind("dapg_" + key, &(config_->dapg.*member), help);
  bindings_.back()->family = Binding::Family::kDapg;
}

void TrainFlags::BindEnum(const std::string& key, std::string* target, const std::string& help,
                          std::function<std::string(const CoLConfig&)> from_variant) {
  Bind(key, target, help);
  bindings_.back()->family = Binding::Family::kCoL;
  CLI::Option* opt = bindings_.back()->option;
  bindings_.back()->fallback = [opt, target, from_variant](const CoLConfig& variant) {
    if (opt->count() == 0) *target = from_variant(variant);
  };
}

TrainFlags::TrainFlags(CLI::App* app, TrainConfig* c) : app_(app), config_(c) {
  SetTomlConfig(*app_, "--config", "TOML config file (keys are the long flag names)");
  app_->allow_config_extras(CLI::config_extras_mode::error);
  app_->add_option("--log-level", log_level_, std::string("Log level: ") + LogLevelNames())
      ->capture_default_str();
  // The variant goes first: its defaults fill every learner field left unset.
  BindLearner("variant", &CoLConfig::variant,
              "Algorithm: col, col-pt, col-bc, col-per, bc-ddpg, ddpg, bc, dapg");
  bindings_.back()->family = Binding::Family::kRun;
  Bind("env", &c->env, "Environment (registry name or gym id)");
  Bind("demos", &c->demos, "Demonstration file (col-env record)");
  Bind("out", &c->out, "Run folder");
  Bind("seed", &c->seed, "Seed of networks, replay sampling, episodes and noise");
  Bind("env_steps", &c->env_steps, "Environment steps of the RL phase");
  Bind("resume", &c->resume, "Continue from OUT/checkpoints");
  Bind("num_envs", &c->num_envs, "Environments stepped together");
  Bind("noise", &c->noise, "Exploration noise: gaussian, ou, none, policy (dapg)");
  Bind("noise_sigma", &c->noise_sigma, "Std of Gaussian noise / OU sigma");
  Bind("ou_theta", &c->ou_theta, "Ornstein-Uhlenbeck mean reversion");
  Bind("env_steps_per_cycle", &c->env_steps_per_cycle, "Env steps between blocks of updates");
  Bind("selector", &c->selector, "Replay selector (empty: from the variant)");
  Bind("agent_capacity", &c->agent_capacity, "Agent FIFO capacity (transitions)");
  Bind("min_replay_size", &c->min_replay_size, "Agent transitions before the first RL update");
  Bind("per_alpha", &c->per_alpha, "PER priority exponent");
  Bind("per_beta", &c->per_beta, "PER importance-weight exponent");
  Bind("per_epsilon", &c->per_epsilon, "Added to |TD error| for priorities");
  Bind("eval_every", &c->eval_every, "Env steps between evaluations");
  Bind("eval_episodes", &c->eval_episodes, "Deterministic episodes per evaluation");
  Bind("eval_seed", &c->eval_seed, "First evaluation seed");
  Bind("log_every", &c->log_every, "Env steps (pre-training: updates) between metrics rows");
  Bind("checkpoint_every", &c->checkpoint_every, "Env steps between checkpoints (0: at the end)");
  Bind("progress_seconds", &c->progress_seconds,
       "Seconds between progress lines (0: the last line only)");

  BindLearner("lambda_q1", &CoLConfig::lambda_q1, "Weight of the 1-step TD loss");
  BindLearner("lambda_bc", &CoLConfig::lambda_bc, "Weight of behaviour cloning");
  BindLearner("lambda_a", &CoLConfig::lambda_a, "Weight of the actor loss -Q(s, pi(s))");
  BindLearner("lambda_l2q", &CoLConfig::lambda_l2q, "L2 on critic weight matrices");
  BindLearner("lambda_l2pi", &CoLConfig::lambda_l2pi, "L2 on actor weight matrices");
  BindLearner("batch_size", &CoLConfig::batch_size, "Transitions per gradient step");
  BindLearner("actor_lr", &CoLConfig::actor_lr, "Adam learning rate of the actor");
  BindLearner("critic_lr", &CoLConfig::critic_lr, "Adam learning rate of the critic");
  BindLearner("gamma", &CoLConfig::gamma, "Discount");
  BindLearner("tau", &CoLConfig::tau, "Polyak rate of the targets");
  BindLearner("actor_hidden", &CoLConfig::actor_hidden, "Actor hidden widths");
  BindLearner("critic_hidden", &CoLConfig::critic_hidden, "Critic hidden widths");
  BindEnum("hidden_activation", &activation_, "Hidden activation: elu, relu, tanh",
           [](const CoLConfig& v) { return nn::ActivationName(v.hidden_activation); });
  BindEnum("critic_action_join", &critic_join_, "Where the action enters the critic",
           [](const CoLConfig& v) { return CriticActionJoinName(v.critic_action_join); });
  BindLearner("pretrain_steps", &CoLConfig::pretrain_steps, "Pre-training gradient steps (L)");
  BindLearner("updates_per_env_step", &CoLConfig::updates_per_env_step,
              "RL gradient steps per env step");
  BindLearner("expert_fraction", &CoLConfig::expert_fraction, "Expert share of an RL batch");
  BindLearner("prioritized_replay", &CoLConfig::prioritized_replay, "Sample with PER");
  BindEnum("pretrain_loss", &pretrain_loss_, "Pre-training loss: none, bc, actor_critic",
           [](const CoLConfig& v) { return PhaseLossName(v.pretrain_loss); });
  BindEnum("train_loss", &train_loss_, "RL-phase loss: none, bc, actor_critic",
           [](const CoLConfig& v) { return PhaseLossName(v.train_loss); });
  BindLearner("bc_on_whole_batch", &CoLConfig::bc_on_whole_batch,
              "BC on every sample (authors' code) instead of expert samples only");
  BindLearner("truncation_as_terminal", &CoLConfig::truncation_as_terminal,
              "No bootstrap at time-limit ends (authors' code)");
  BindLearner("twin_critic", &CoLConfig::twin_critic,
              "Two critics, TD target from the smaller target Q (TD3; not in the paper)");
  BindLearner("q_filter", &CoLConfig::q_filter,
              "RL-phase BC only where Q(s, a) > Q(s, pi(s)) (Nair et al.; not in the paper)");
  BindLearner("q_filter_after", &CoLConfig::q_filter_after,
              "RL-phase updates before the Q-filter applies");
  BindLearner("use_importance_weights", &CoLConfig::use_importance_weights,
              "Weight the TD loss by PER importance weights");
  BindLearner("reward_scale", &CoLConfig::reward_scale, "Reward multiplier before the TD target");
  BindLearner("obs_clip", &CoLConfig::obs_clip, "Observation clip (0: off)");
  BindLearner("threads", &CoLConfig::threads, "Eigen threads");

  BindDapg("policy_hidden", &DapgConfig::policy_hidden, "DAPG policy mean hidden widths (tanh)");
  BindDapg("init_log_std", &DapgConfig::init_log_std, "DAPG initial log std");
  BindDapg("min_log_std", &DapgConfig::min_log_std, "DAPG log std floor");
  BindDapg("trajectories_per_iteration", &DapgConfig::trajectories_per_iteration,
           "DAPG trajectories per NPG iteration");
  BindDapg("delta", &DapgConfig::delta, "DAPG normalized step size (step KL ~ delta / 2)");
  BindDapg("cg_iterations", &DapgConfig::cg_iterations, "DAPG conjugate-gradient iterations");
  BindDapg("cg_damping", &DapgConfig::cg_damping, "DAPG damping added to the Fisher in CG");
  BindDapg("gamma", &DapgConfig::gamma, "DAPG discount");
  BindDapg("gae_lambda", &DapgConfig::gae_lambda, "DAPG GAE lambda");
  BindDapg("lambda0", &DapgConfig::lambda0, "DAPG demonstration pseudo-advantage at iteration 0");
  BindDapg("lambda1", &DapgConfig::lambda1, "DAPG decay of the pseudo-advantage per iteration");
  BindDapg("bc_epochs", &DapgConfig::bc_epochs, "DAPG BC pre-training epochs (0: none)");
  BindDapg("bc_batch_size", &DapgConfig::bc_batch_size, "DAPG BC minibatch size");
  BindDapg("bc_lr", &DapgConfig::bc_lr, "DAPG BC Adam learning rate");
  BindDapg("baseline_hidden", &DapgConfig::baseline_hidden, "DAPG value baseline hidden widths");
  BindDapg("baseline_lr", &DapgConfig::baseline_lr, "DAPG value baseline Adam learning rate");
  BindDapg("baseline_epochs", &DapgConfig::baseline_epochs, "DAPG value baseline epochs per fit");
  BindDapg("baseline_batch_size", &DapgConfig::baseline_batch_size,
           "DAPG value baseline minibatch size");
}

bool TrainFlags::Applies(const Binding& b) const {
  const bool dapg = config_->learner.variant == "dapg";
  return b.family == Binding::Family::kRun || (b.family == Binding::Family::kDapg) == dapg;
}

TrainFlags::~TrainFlags() = default;

Status TrainFlags::Resolve() {
  COL_ASSIGN_OR_RETURN(CoLConfig variant, VariantConfig(config_->learner.variant));
  for (auto& b : bindings_) {
    if (!Applies(*b) && b->option->count() > 0) {
      return InvalidArgument(
          fmt::format("{}: not a setting of variant {}", b->key, config_->learner.variant));
    }
    if (b->fallback) b->fallback(variant);
    if (b->key == "noise" && config_->learner.variant == "dapg" && b->option->count() == 0) {
      config_->noise = "policy";  // DAPG explores with its own Gaussian policy
    }
  }
  COL_ASSIGN_OR_RETURN(config_->learner.pretrain_loss,
                       ParsePhaseLoss("pretrain_loss", pretrain_loss_));
  COL_ASSIGN_OR_RETURN(config_->learner.train_loss, ParsePhaseLoss("train_loss", train_loss_));
  auto act = nn::ParseActivation(activation_);
  if (!act.ok()) return act.status().WithContext("hidden_activation");
  config_->learner.hidden_activation = *act;
  COL_ASSIGN_OR_RETURN(config_->learner.critic_action_join, ParseJoin(critic_join_));
  return ValidateTrainConfig(*config_);
}

std::string TrainFlags::ToToml() const {
  std::string out = "# col-train resolved config (loads back with --config)\n";
  for (const auto& b : bindings_) {
    if (b->key == "resume" || b->key == "out") continue;  // properties of one invocation
    if (!Applies(*b)) continue;                           // another variant's setting
    out += fmt::format("{} = {}  # {}\n", b->key, b->value(), b->help);
  }
  return out;
}

}  // namespace col::learner
