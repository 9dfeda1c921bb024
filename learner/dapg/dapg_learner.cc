#include "learner/dapg/dapg_learner.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <random>
#include <sstream>
#include <string>

#include "learner/dapg/fisher_vector_product.h"
#include "learner/dapg/gae.h"
#include "learner/dapg/gaussian_policy.h"
#include "learner/dapg/npg.h"
#include "learner/dapg/value_baseline.h"
#include "learner/nn/adam.h"
#include "learner/nn/snapshot.h"

namespace col::learner {
namespace {

constexpr char kActor[] = "actor";
constexpr char kBaseline[] = "baseline";
constexpr char kPretrainCounter[] = "pretrain_steps_done";
constexpr char kIterationCounter[] = "dapg_iterations";
constexpr char kRng[] = "dapg";

ValueBaselineConfig BaselineConfig(const DapgConfig& c) {
  return ValueBaselineConfig{.hidden = c.baseline_hidden,
                             .learning_rate = c.baseline_lr,
                             .epochs = c.baseline_epochs,
                             .batch_size = c.baseline_batch_size};
}

Status CheckRows(const Batch& b, int obs_dim, int action_dim, const std::string& what) {
  if (b.obs_dim != obs_dim || b.action_dim != action_dim) {
    return InvalidArgument(what + ": obs_dim/action_dim are " + std::to_string(b.obs_dim) + "/" +
                           std::to_string(b.action_dim) + ", the learner was built for " +
                           std::to_string(obs_dim) + "/" + std::to_string(action_dim));
  }
  const auto n = static_cast<size_t>(b.size);
  const auto check = [&](const char* field, size_t actual, size_t expected) -> Status {
    if (actual == expected) return Status::Ok();
    return InvalidArgument(what + ": " + field + " has " + std::to_string(actual) +
                           " values, expected " + std::to_string(expected));
  };
  COL_RETURN_IF_ERROR(check("obs", b.obs.size(), n * static_cast<size_t>(obs_dim)));
  COL_RETURN_IF_ERROR(check("action", b.action.size(), n * static_cast<size_t>(action_dim)));
  return Status::Ok();
}

nn::Matrix Columns(const std::vector<float>& data, int rows, int cols) {
  return Eigen::Map<const nn::Matrix>(data.data(), rows, cols);
}

}  // namespace

struct DapgLearner::State {
  State(const DapgConfig& c, int obs, int act)
      : config(c),
        obs_dim(obs),
        action_dim(act),
        policy(obs, act, c.policy_hidden, c.init_log_std, c.min_log_std),
        bc_adam(nn::AdamConfig{.learning_rate = c.bc_lr}, policy.mean().spec()),
        baseline(obs, BaselineConfig(c)) {}

  DapgConfig config;
  int obs_dim;
  int action_dim;
  GaussianPolicy policy;
  nn::Adam bc_adam;
  ValueBaseline baseline;
  nn::Matrix demo_obs;     // obs_dim x m
  nn::Matrix demo_action;  // action_dim x m
  uint64_t learner_step = 0;
  uint64_t pretrain_steps = 0;
  uint64_t iterations = 0;
  std::mt19937_64 rng;  // initialisation, then the baseline's minibatches

  Status BcStep(const Batch& batch, UpdateStats* stats);
  Status Iteration(const Batch& batch, UpdateStats* stats);
  double DemoMse() const;
};

Status DapgLearner::State::BcStep(const Batch& b, UpdateStats* stats) {
  const nn::Matrix obs = Columns(b.obs, obs_dim, b.size);
  const nn::Matrix action = Columns(b.action, action_dim, b.size);
  nn::MlpTape tape;
  const nn::Matrix& mu = policy.mean().Forward(obs, nn::Matrix(), &tape);
  const nn::Matrix diff = mu - action;
  const auto count = static_cast<float>(diff.size());
  stats->loss_bc = static_cast<double>(diff.squaredNorm()) / count;
  nn::MlpParams grads = nn::MlpParams::Zeros(policy.mean().spec());
  policy.mean().Backward(&tape, diff * (2.0f / count), &grads, nullptr, nullptr);
  bc_adam.Step(grads, &policy.mutable_mean());
  stats->actor_updated = true;
  ++pretrain_steps;
  return Status::Ok();
}

double DapgLearner::State::DemoMse() const {
  if (demo_obs.cols() == 0) return 0.0;
  return static_cast<double>((policy.Mean(demo_obs) - demo_action).squaredNorm()) /
         static_cast<double>(demo_action.size());
}

Status DapgLearner::State::Iteration(const Batch& b, UpdateStats* stats) {
  const auto n = static_cast<size_t>(b.size);
  for (const auto& [field, size] : {std::pair{"reward", b.reward.size()},
                                    {"terminal", b.terminal.size()},
                                    {"truncated", b.truncated.size()}}) {
    if (size != n) {
      return InvalidArgument(std::string("batch: ") + field + " has " + std::to_string(size) +
                             " values, expected " + std::to_string(n));
    }
  }
  if (stats->expert_count > 0) {
    return InvalidArgument("batch: " + std::to_string(stats->expert_count) +
                           " expert rows in a DAPG iteration, which trains on its own "
                           "trajectories only (selector queue)");
  }
  COL_ASSIGN_OR_RETURN(const std::vector<Episode> episodes, SplitEpisodes(b.terminal, b.truncated));
  const nn::Matrix obs = Columns(b.obs, obs_dim, b.size);
  const nn::Matrix action = Columns(b.action, action_dim, b.size);
  const Eigen::VectorXd rewards =
      Eigen::Map<const Eigen::VectorXf>(b.reward.data(), b.size).cast<double>();

  const nn::Matrix features = ValueBaseline::Features(obs, episodes);
  const Eigen::VectorXd values = baseline.Predict(features);
  const Advantages adv = ComputeGae(rewards, values, episodes, config.gamma, config.gae_lambda);
  const Eigen::VectorXd whitened = Whiten(adv.advantage);

  // The authors' DAPG gradient: sum over agent and demonstration pairs of
  // A grad log pi, over the number of agent samples.
  FlatVector g = policy.LogLikelihoodGradient(obs, action, whitened);
  const double demo_weight =
      config.lambda0 * std::pow(config.lambda1, static_cast<double>(iterations));
  if (demo_obs.cols() > 0 && demo_weight > 0) {
    g += policy.LogLikelihoodGradient(demo_obs, demo_action,
                                      Eigen::VectorXd::Constant(demo_obs.cols(), demo_weight));
  }
  g /= static_cast<double>(b.size);

  const GaussianPolicy old = policy;
  FisherVectorProduct fisher(old, obs);
  const NpgStep step = NaturalGradientStep([&](const FlatVector& v) { return fisher(v); }, g,
                                           config.delta, config.cg_iterations, config.cg_damping);
  policy.SetFlat(old.Flat() + step.step);
  const double kl = MeanKl(old, policy, obs);
  stats->loss_q = baseline.Fit(features, adv.returns, rng);
  stats->loss_actor = kl;
  stats->loss_bc = DemoMse();
  stats->q_mean = values.mean();
  stats->actor_updated = true;
  stats->critic_updated = true;
  spdlog::debug(
      "dapg iteration {}: {} transitions, {} episodes, demo weight {:.3g}, alpha {:.3g}, "
      "g'F^-1g {:.3g}, kl {:.4f}, baseline mse {:.3g}",
      iterations, b.size, episodes.size(), demo_weight, step.alpha, step.g_x, kl, stats->loss_q);
  ++iterations;
  return Status::Ok();
}

DapgLearner::DapgLearner(std::unique_ptr<State> state) : state_(std::move(state)) {}
DapgLearner::~DapgLearner() = default;

Result<std::unique_ptr<DapgLearner>> DapgLearner::Create(const DapgConfig& config, int obs_dim,
                                                         int action_dim, const Batch& demos) {
  COL_RETURN_IF_ERROR(ValidateDapgConfig(config));
  if (obs_dim <= 0 || action_dim <= 0) {
    return InvalidArgument("learner: obs_dim " + std::to_string(obs_dim) + " and action_dim " +
                           std::to_string(action_dim) + " must be > 0");
  }
  auto state = std::make_unique<State>(config, obs_dim, action_dim);
  if (demos.size > 0) {
    COL_RETURN_IF_ERROR(CheckRows(demos, obs_dim, action_dim, "demonstrations"));
    state->demo_obs = Columns(demos.obs, obs_dim, demos.size);
    state->demo_action = Columns(demos.action, action_dim, demos.size);
  }
  state->rng.seed(config.seed);
  state->policy.Initialize(state->rng);
  state->baseline.Initialize(state->rng);
  return std::unique_ptr<DapgLearner>(new DapgLearner(std::move(state)));
}

Status DapgLearner::Update(const Batch& batch, Phase phase, UpdateStats* stats) {
  State& s = *state_;
  *stats = UpdateStats();
  if (batch.size <= 0) return InvalidArgument("batch: size is " + std::to_string(batch.size));
  COL_RETURN_IF_ERROR(CheckRows(batch, s.obs_dim, s.action_dim, "batch"));
  stats->expert_count = batch.CountExpert();
  COL_RETURN_IF_ERROR(phase == Phase::kPretrain ? s.BcStep(batch, stats)
                                                : s.Iteration(batch, stats));
  ++s.learner_step;
  return Status::Ok();
}

WeightSnapshot DapgLearner::ActorSnapshot() const {
  const State& s = *state_;
  WeightSnapshot snap = nn::ToSnapshot(s.policy.mean(), kActor);
  snap.set_learner_step(s.learner_step);
  snap.set_obs_dim(static_cast<uint32_t>(s.obs_dim));
  snap.set_action_dim(static_cast<uint32_t>(s.action_dim));
  for (float v : s.policy.log_std()) snap.add_action_log_std(v);
  return snap;
}

void DapgLearner::SaveCheckpoint(LearnerCheckpoint* ckpt) const {
  const State& s = *state_;
  ckpt->set_phase(s.pretrain_steps < pretrain_steps_total() ? "pretrain" : "train");
  ckpt->set_learner_step(s.learner_step);
  *ckpt->mutable_actor() = ActorSnapshot();
  *ckpt->mutable_critic() = nn::ToSnapshot(s.baseline.net(), kBaseline);
  nn::SaveAdam(s.bc_adam, kActor, ckpt->mutable_actor_adam());
  nn::SaveAdam(s.baseline.adam(), kBaseline, ckpt->mutable_critic_adam());
  (*ckpt->mutable_counters())[kPretrainCounter] = static_cast<double>(s.pretrain_steps);
  (*ckpt->mutable_counters())[kIterationCounter] = static_cast<double>(s.iterations);
  std::ostringstream rng;
  rng << s.rng;
  (*ckpt->mutable_rng_state())[kRng] = rng.str();
}

Status DapgLearner::LoadCheckpoint(const LearnerCheckpoint& ckpt) {
  const State& cur = *state_;
  auto next = std::make_unique<State>(cur.config, cur.obs_dim, cur.action_dim);
  next->demo_obs = cur.demo_obs;
  next->demo_action = cur.demo_action;
  const auto ctx = [](const char* what) { return std::string("learner checkpoint: ") + what; };
  COL_RETURN_IF_ERROR(nn::FromSnapshot(ckpt.actor(), kActor, &next->policy.mutable_mean())
                          .WithContext(ctx("actor")));
  if (ckpt.actor().action_log_std_size() != cur.action_dim) {
    return InvalidArgument(
        ctx("actor: action_log_std has ") + std::to_string(ckpt.actor().action_log_std_size()) +
        " values, expected " + std::to_string(cur.action_dim) + " (not a DAPG checkpoint?)");
  }
  next->policy.set_log_std(
      Eigen::Map<const nn::Vector>(ckpt.actor().action_log_std().data(), cur.action_dim));
  COL_RETURN_IF_ERROR(nn::FromSnapshot(ckpt.critic(), kBaseline, &next->baseline.mutable_net())
                          .WithContext(ctx("critic (the value baseline)")));
  COL_RETURN_IF_ERROR(
      nn::LoadAdam(ckpt.actor_adam(), kActor, next->policy.mean().spec(), &next->bc_adam)
          .WithContext(ctx("actor_adam")));
  COL_RETURN_IF_ERROR(nn::LoadAdam(ckpt.critic_adam(), kBaseline, next->baseline.net().spec(),
                                   &next->baseline.mutable_adam())
                          .WithContext(ctx("critic_adam")));
  next->learner_step = ckpt.learner_step();
  Result<uint64_t> pretrain = nn::ReadCounter(ckpt, kPretrainCounter);
  if (!pretrain.ok()) return pretrain.status().WithContext(ctx("counters"));
  Result<uint64_t> iterations = nn::ReadCounter(ckpt, kIterationCounter);
  if (!iterations.ok()) return iterations.status().WithContext(ctx("counters"));
  next->pretrain_steps = *pretrain;
  next->iterations = *iterations;
  const auto rng = ckpt.rng_state().find(kRng);
  if (rng == ckpt.rng_state().end()) return DataLoss(ctx("rng_state 'dapg' is missing"));
  std::istringstream in(rng->second);
  in >> next->rng;
  if (in.fail()) return DataLoss(ctx("rng_state 'dapg' does not parse"));
  state_ = std::move(next);
  return Status::Ok();
}

uint64_t DapgLearner::learner_step() const { return state_->learner_step; }
uint64_t DapgLearner::pretrain_steps_done() const { return state_->pretrain_steps; }
uint64_t DapgLearner::pretrain_steps_total() const {
  const State& s = *state_;
  const auto m = static_cast<uint64_t>(s.demo_obs.cols());
  if (m == 0 || s.config.bc_epochs == 0) return 0;
  const uint64_t per_epoch =
      std::max<uint64_t>(1, m / static_cast<uint64_t>(s.config.bc_batch_size));
  return static_cast<uint64_t>(s.config.bc_epochs) * per_epoch;
}
int DapgLearner::batch_size(Phase phase) const {
  return phase == Phase::kPretrain ? state_->config.bc_batch_size : 0;
}
const DapgConfig& DapgLearner::config() const { return state_->config; }
uint64_t DapgLearner::iterations() const { return state_->iterations; }
std::vector<double> DapgLearner::FlatPolicy() const {
  const FlatVector v = state_->policy.Flat();
  return std::vector<double>(v.data(), v.data() + v.size());
}

}  // namespace col::learner
