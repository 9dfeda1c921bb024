#include "learner/col/col_learner.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <sstream>
#include <string>

#include "learner/col/losses.h"
#include "learner/nn/adam.h"
#include "learner/nn/mlp.h"
#include "learner/nn/policy.h"
#include "learner/nn/snapshot.h"

namespace col::learner {
namespace {

constexpr char kActor[] = "actor";
constexpr char kCritic[] = "critic";
constexpr char kActorTarget[] = "actor_target";
constexpr char kCriticTarget[] = "critic_target";
constexpr char kCritic2[] = "critic2";
constexpr char kCritic2Target[] = "critic2_target";
constexpr char kPretrainCounter[] = "pretrain_steps_done";
constexpr char kInitRng[] = "learner_init";

nn::MlpSpec ActorSpec(const CoLConfig& c, int obs_dim, int action_dim) {
  nn::MlpSpec s;
  s.input_dim = obs_dim;
  s.hidden = c.actor_hidden;
  s.output_dim = action_dim;
  s.hidden_activation = c.hidden_activation;
  s.output_activation = nn::Activation::kTanh;
  return s;
}

nn::MlpSpec CriticSpec(const CoLConfig& c, int obs_dim, int action_dim) {
  nn::MlpSpec s;
  s.input_dim = obs_dim;
  s.hidden = c.critic_hidden;
  s.output_dim = 1;
  s.hidden_activation = c.hidden_activation;
  s.output_activation = nn::Activation::kIdentity;
  s.side_input_dim = action_dim;
  s.side_input_layer = c.critic_action_join == CriticActionJoin::kInput ? 0 : 1;
  return s;
}

nn::AdamConfig AdamFor(const CoLConfig& c, float lr) {
  return nn::AdamConfig{lr, c.adam_beta1, c.adam_beta2, c.adam_epsilon};
}

Status CheckSize(const char* field, size_t actual, size_t expected) {
  if (actual == expected) return Status::Ok();
  return InvalidArgument("batch: " + std::string(field) + " has " + std::to_string(actual) +
                         " values, expected " + std::to_string(expected));
}

}  // namespace

struct CoLLearner::State {
  State(const CoLConfig& c, int obs, int act)
      : config(c),
        obs_dim(obs),
        action_dim(act),
        actor(ActorSpec(c, obs, act)),
        critic(CriticSpec(c, obs, act)),
        actor_target(actor.spec()),
        critic_target(critic.spec()),
        actor_adam(AdamFor(c, c.actor_lr), actor.spec()),
        critic_adam(AdamFor(c, c.critic_lr), critic.spec()),
        actor_grad(nn::MlpParams::Zeros(actor.spec())),
        critic_grad(nn::MlpParams::Zeros(critic.spec())) {
    if (c.twin_critic) {
      critic2.emplace(critic.spec());
      critic2_target.emplace(critic.spec());
      critic2_adam.emplace(AdamFor(c, c.critic_lr), critic.spec());
    }
  }

  // The networks and optimiser state a checkpoint restores, copied as a unit.
  CoLConfig config;
  int obs_dim;
  int action_dim;
  nn::Mlp actor;
  nn::Mlp critic;
  nn::Mlp actor_target;
  nn::Mlp critic_target;
  nn::Adam actor_adam;
  nn::Adam critic_adam;
  uint64_t learner_step = 0;
  uint64_t pretrain_steps = 0;
  std::mt19937_64 init_rng;

  // Scratch, reused every step.
  TrainingBatch batch;
  LossWorkspace workspace;
  nn::MlpParams actor_grad;
  nn::MlpParams critic_grad;

  // twin_critic: the second critic (none without it) and the first target
  // critic's y, kept while the second's is computed.
  std::optional<nn::Mlp> critic2;
  std::optional<nn::Mlp> critic2_target;
  std::optional<nn::Adam> critic2_adam;
  nn::RowVector target1;

  // Validates `b` and converts it into `batch`.
  Status Fill(const Batch& b);
  // `net`'s weights named `name`, with dims and step set.
  WeightSnapshot Snapshot(const nn::Mlp& net, const char* name) const;
};

Status CoLLearner::State::Fill(const Batch& b) {
  if (b.obs_dim != obs_dim || b.action_dim != action_dim) {
    return InvalidArgument("batch: obs_dim/action_dim are " + std::to_string(b.obs_dim) + "/" +
                           std::to_string(b.action_dim) + ", the learner was built for " +
                           std::to_string(obs_dim) + "/" + std::to_string(action_dim));
  }
  if (b.size <= 0) return InvalidArgument("batch: size is " + std::to_string(b.size));
  const auto n = static_cast<size_t>(b.size);
  COL_RETURN_IF_ERROR(CheckSize("obs", b.obs.size(), n * static_cast<size_t>(obs_dim)));
  COL_RETURN_IF_ERROR(CheckSize("next_obs", b.next_obs.size(), n * static_cast<size_t>(obs_dim)));
  COL_RETURN_IF_ERROR(CheckSize("action", b.action.size(), n * static_cast<size_t>(action_dim)));
  COL_RETURN_IF_ERROR(CheckSize("reward", b.reward.size(), n));
  COL_RETURN_IF_ERROR(CheckSize("terminal", b.terminal.size(), n));
  COL_RETURN_IF_ERROR(CheckSize("truncated", b.truncated.size(), n));
  COL_RETURN_IF_ERROR(CheckSize("buffer", b.buffer.size(), n));
  if (!b.weight.empty()) COL_RETURN_IF_ERROR(CheckSize("weight", b.weight.size(), n));

  using ConstMap = Eigen::Map<const nn::Matrix>;
  batch.obs = ConstMap(b.obs.data(), obs_dim, b.size);
  batch.next_obs = ConstMap(b.next_obs.data(), obs_dim, b.size);
  if (config.obs_clip > 0.0f) {
    nn::ClipObservations(std::span<float>(batch.obs.data(), static_cast<size_t>(batch.obs.size())),
                         config.obs_clip);
    nn::ClipObservations(
        std::span<float>(batch.next_obs.data(), static_cast<size_t>(batch.next_obs.size())),
        config.obs_clip);
  }
  batch.action = ConstMap(b.action.data(), action_dim, b.size);
  batch.reward = config.reward_scale * Eigen::Map<const nn::RowVector>(b.reward.data(), b.size);
  batch.not_done.resize(b.size);
  batch.weight.resize(b.size);
  batch.bc_mask.resize(b.size);
  const bool weighted = config.use_importance_weights && !b.weight.empty();
  for (int i = 0; i < b.size; ++i) {
    const auto ui = static_cast<size_t>(i);
    const bool stop =
        b.terminal[ui] != 0 || (config.truncation_as_terminal && b.truncated[ui] != 0);
    batch.not_done[i] = stop ? 0.0f : 1.0f;
    batch.weight[i] = weighted ? b.weight[ui] : 1.0f;
    batch.bc_mask[i] = config.bc_on_whole_batch || b.buffer[ui] == BUFFER_EXPERT ? 1.0f : 0.0f;
  }
  return Status::Ok();
}

CoLLearner::CoLLearner(std::unique_ptr<State> state) : state_(std::move(state)) {}
CoLLearner::~CoLLearner() = default;

Result<std::unique_ptr<CoLLearner>> CoLLearner::Create(const CoLConfig& config, int obs_dim,
                                                       int action_dim) {
  COL_RETURN_IF_ERROR(ValidateConfig(config));
  if (obs_dim <= 0 || action_dim <= 0) {
    return InvalidArgument("learner: obs_dim " + std::to_string(obs_dim) + " and action_dim " +
                           std::to_string(action_dim) + " must be > 0");
  }
  Eigen::setNbThreads(config.threads);
  auto state = std::make_unique<State>(config, obs_dim, action_dim);
  state->init_rng.seed(config.seed);
  state->actor.Initialize(state->init_rng);
  state->critic.Initialize(state->init_rng);
  state->actor_target = state->actor;
  state->critic_target = state->critic;
  if (config.twin_critic) {  // drawn last: without it, the other networks are as before
    state->critic2->Initialize(state->init_rng);
    state->critic2_target = state->critic2;
  }
  return std::unique_ptr<CoLLearner>(new CoLLearner(std::move(state)));
}

Status CoLLearner::Update(const Batch& batch, Phase phase, UpdateStats* stats) {
  State& s = *state_;
  const PhaseLoss loss = phase == Phase::kPretrain ? s.config.pretrain_loss : s.config.train_loss;
  *stats = UpdateStats();
  if (loss == PhaseLoss::kNone) return Status::Ok();
  COL_RETURN_IF_ERROR(s.Fill(batch));
  for (BufferKind k : batch.buffer) stats->expert_count += k == BUFFER_EXPERT ? 1 : 0;

  LossWeights w{s.config.lambda_q1, s.config.lambda_a, s.config.lambda_bc, s.config.lambda_l2q,
                s.config.lambda_l2pi};
  if (loss == PhaseLoss::kBc) {
    w.q1 = 0.0f;
    w.a = 0.0f;
    w.bc = 1.0f;
  } else {
    w.q_filter =
        s.config.q_filter && phase == Phase::kTrain &&
        s.learner_step - s.pretrain_steps >= static_cast<uint64_t>(s.config.q_filter_after);
    ComputeTdTargets(s.actor_target, s.critic_target, s.batch, s.config.gamma, &s.workspace);
    if (s.config.twin_critic) {
      // y is monotone in Q' (gamma >= 0, not_done in {0, 1}), so the smaller y is
      // r + gamma not_done min(Q1', Q2'), rounded the same way.
      s.target1 = s.workspace.target;
      ComputeTdTargets(s.actor_target, *s.critic2_target, s.batch, s.config.gamma, &s.workspace);
      s.workspace.target = s.workspace.target.cwiseMin(s.target1);
      // The second critic first: the first's loss leaves its TD errors in the
      // workspace (the priorities and stats are the first critic's).
      CriticLoss(*s.critic2, s.batch, w, &s.workspace, &s.critic_grad);
      s.critic2_adam->Step(s.critic_grad, &*s.critic2);
    }
    const CriticLossValue c = CriticLoss(s.critic, s.batch, w, &s.workspace, &s.critic_grad);
    s.critic_adam.Step(s.critic_grad, &s.critic);
    stats->loss_q = c.q1;
    stats->loss_l2_q = c.l2;
    stats->q_mean = c.q_mean;
    stats->critic_updated = true;
    stats->td_error.assign(s.workspace.td.data(), s.workspace.td.data() + s.workspace.td.size());
  }
  const ActorLossValue a = ActorLoss(s.actor, s.critic, s.batch, w, &s.workspace, &s.actor_grad);
  s.actor_adam.Step(s.actor_grad, &s.actor);
  stats->loss_actor = a.a;
  stats->loss_bc = a.bc;
  stats->loss_l2_pi = a.l2;
  stats->actor_updated = true;

  nn::PolyakUpdate(s.actor, s.config.tau, &s.actor_target);
  nn::PolyakUpdate(s.critic, s.config.tau, &s.critic_target);
  if (s.config.twin_critic) nn::PolyakUpdate(*s.critic2, s.config.tau, &*s.critic2_target);
  ++s.learner_step;
  if (phase == Phase::kPretrain) ++s.pretrain_steps;
  return Status::Ok();
}

WeightSnapshot CoLLearner::State::Snapshot(const nn::Mlp& net, const char* name) const {
  WeightSnapshot snap = nn::ToSnapshot(net, name);
  snap.set_learner_step(learner_step);
  snap.set_obs_dim(static_cast<uint32_t>(obs_dim));
  snap.set_action_dim(static_cast<uint32_t>(action_dim));
  return snap;
}

WeightSnapshot CoLLearner::ActorSnapshot() const {
  WeightSnapshot snap = state_->Snapshot(state_->actor, kActor);
  snap.set_obs_clip(state_->config.obs_clip);
  return snap;
}

void CoLLearner::SaveCheckpoint(LearnerCheckpoint* ckpt) const {
  const State& s = *state_;
  ckpt->set_phase(s.pretrain_steps < static_cast<uint64_t>(s.config.pretrain_steps) ? "pretrain"
                                                                                    : "train");
  ckpt->set_learner_step(s.learner_step);
  *ckpt->mutable_actor() = s.Snapshot(s.actor, kActor);
  *ckpt->mutable_critic() = s.Snapshot(s.critic, kCritic);
  *ckpt->mutable_actor_target() = s.Snapshot(s.actor_target, kActorTarget);
  *ckpt->mutable_critic_target() = s.Snapshot(s.critic_target, kCriticTarget);
  nn::SaveAdam(s.actor_adam, kActor, ckpt->mutable_actor_adam());
  nn::SaveAdam(s.critic_adam, kCritic, ckpt->mutable_critic_adam());
  if (s.config.twin_critic) {
    *ckpt->mutable_critic2() = s.Snapshot(*s.critic2, kCritic2);
    *ckpt->mutable_critic2_target() = s.Snapshot(*s.critic2_target, kCritic2Target);
    nn::SaveAdam(*s.critic2_adam, kCritic2, ckpt->mutable_critic2_adam());
  }
  (*ckpt->mutable_counters())[kPretrainCounter] = static_cast<double>(s.pretrain_steps);
  std::ostringstream rng;
  rng << s.init_rng;
  (*ckpt->mutable_rng_state())[kInitRng] = rng.str();
}

Status CoLLearner::LoadCheckpoint(const LearnerCheckpoint& ckpt) {
  const State& cur = *state_;
  auto next = std::make_unique<State>(cur.config, cur.obs_dim, cur.action_dim);
  const auto ctx = [](const char* what) { return std::string("learner checkpoint: ") + what; };
  COL_RETURN_IF_ERROR(
      nn::FromSnapshot(ckpt.actor(), kActor, &next->actor).WithContext(ctx("actor")));
  COL_RETURN_IF_ERROR(
      nn::FromSnapshot(ckpt.critic(), kCritic, &next->critic).WithContext(ctx("critic")));
  COL_RETURN_IF_ERROR(nn::FromSnapshot(ckpt.actor_target(), kActorTarget, &next->actor_target)
                          .WithContext(ctx("actor_target")));
  COL_RETURN_IF_ERROR(nn::FromSnapshot(ckpt.critic_target(), kCriticTarget, &next->critic_target)
                          .WithContext(ctx("critic_target")));
  COL_RETURN_IF_ERROR(nn::LoadAdam(ckpt.actor_adam(), kActor, next->actor.spec(), &next->actor_adam)
                          .WithContext(ctx("actor_adam")));
  COL_RETURN_IF_ERROR(
      nn::LoadAdam(ckpt.critic_adam(), kCritic, next->critic.spec(), &next->critic_adam)
          .WithContext(ctx("critic_adam")));
  if (cur.config.twin_critic) {
    COL_RETURN_IF_ERROR(
        nn::FromSnapshot(ckpt.critic2(), kCritic2, &*next->critic2).WithContext(ctx("critic2")));
    COL_RETURN_IF_ERROR(
        nn::FromSnapshot(ckpt.critic2_target(), kCritic2Target, &*next->critic2_target)
            .WithContext(ctx("critic2_target")));
    COL_RETURN_IF_ERROR(
        nn::LoadAdam(ckpt.critic2_adam(), kCritic2, next->critic2->spec(), &*next->critic2_adam)
            .WithContext(ctx("critic2_adam")));
  } else if (ckpt.has_critic2()) {
    return FailedPrecondition(
        ctx("it has a second critic (twin_critic = true); this learner has one (twin_critic = "
            "false)"));
  }
  next->learner_step = ckpt.learner_step();
  Result<uint64_t> pretrain = nn::ReadCounter(ckpt, kPretrainCounter);
  if (!pretrain.ok()) return pretrain.status().WithContext(ctx("counters"));
  next->pretrain_steps = *pretrain;
  const auto rng = ckpt.rng_state().find(kInitRng);
  if (rng != ckpt.rng_state().end()) {
    std::istringstream in(rng->second);
    in >> next->init_rng;
    if (in.fail()) return DataLoss(ctx("rng_state '") + kInitRng + "' does not parse");
  }
  state_ = std::move(next);
  return Status::Ok();
}

const CoLConfig& CoLLearner::config() const { return state_->config; }
int CoLLearner::obs_dim() const { return state_->obs_dim; }
int CoLLearner::action_dim() const { return state_->action_dim; }
uint64_t CoLLearner::learner_step() const { return state_->learner_step; }
uint64_t CoLLearner::pretrain_steps_done() const { return state_->pretrain_steps; }
uint64_t CoLLearner::pretrain_steps_total() const {
  const CoLConfig& c = state_->config;
  return c.pretrain_loss == PhaseLoss::kNone ? 0 : static_cast<uint64_t>(c.pretrain_steps);
}
int CoLLearner::batch_size(Phase) const { return state_->config.batch_size; }
bool CoLLearner::prioritized() const { return state_->config.prioritized_replay; }

std::optional<double> CoLLearner::InitialValue(std::span<const float> obs) const {
  const State& s = *state_;
  if (obs.size() != static_cast<size_t>(s.obs_dim) || s.config.reward_scale == 0.0f ||
      !std::all_of(obs.begin(), obs.end(), [](float v) { return std::isfinite(v); })) {
    return std::nullopt;
  }
  nn::Matrix x = Eigen::Map<const nn::Matrix>(obs.data(), s.obs_dim, 1);
  if (s.config.obs_clip > 0.0f) {
    nn::ClipObservations(std::span<float>(x.data(), static_cast<size_t>(x.size())),
                         s.config.obs_clip);
  }
  nn::MlpTape actor_tape, critic_tape;
  const nn::Matrix action = s.actor.Forward(x, nn::Matrix(), &actor_tape);
  const nn::Matrix& q = s.critic.Forward(x, action, &critic_tape);
  return static_cast<double>(q(0, 0)) / static_cast<double>(s.config.reward_scale);
}

}  // namespace col::learner
