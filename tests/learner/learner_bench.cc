// Benchmarks of the learner: one CoL update at the paper's batch (512) and the
// DDPG baseline's (64) on 3 x 128 networks, and single-sample policy inference.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "learner/col/col_learner.h"
#include "learner/nn/policy.h"
#include "tests/learner/test_util.h"

namespace col::learner {
namespace {

void BM_CoLUpdate(benchmark::State& state) {
  const int batch = static_cast<int>(state.range(0));
  CoLConfig c;
  c.batch_size = batch;
  c.critic_action_join = CriticActionJoin::kInput;  // as the PyTorch peer
  auto learner = std::move(CoLLearner::Create(c, 8, 2)).value();
  const Batch b = testing::MakeBatch(batch, 8, 2, batch / 4, 1);
  UpdateStats stats;
  for (auto _ : state) {
    const Status s = learner->Update(b, Phase::kTrain, &stats);
    benchmark::DoNotOptimize(s);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CoLUpdate)->Arg(512)->Arg(64)->Unit(benchmark::kMicrosecond);

void BM_PolicyAct(benchmark::State& state) {
  auto learner = std::move(CoLLearner::Create(CoLConfig(), 8, 2)).value();
  auto policy = std::move(nn::PolicyNetwork::FromSnapshot(learner->ActorSnapshot())).value();
  std::vector<float> obs(8, 0.3f);
  std::vector<float> action(2);
  for (auto _ : state) {
    policy->Act(obs, action);
    benchmark::DoNotOptimize(action.data());
    obs[0] += 1e-6f;
  }
}
BENCHMARK(BM_PolicyAct)->Unit(benchmark::kNanosecond);

}  // namespace
}  // namespace col::learner
