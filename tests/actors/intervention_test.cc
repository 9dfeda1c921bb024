// A pilot's steps through the actor: EnvironmentLoop with a scripted Cockpit on
// a real LunarLander. The pilot's steps take its action without noise and go to
// the InterventionAdder (expert buffer), the others to the ChunkAdder (agent
// buffer); per episode, the chunks' and segments' step ranges cover every step
// exactly once, none twice (ChunkAdder::Skip keeps the episode's step
// indices), and the counts of interventions and their steps agree everywhere.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>
#include <vector>

#include "actors/actor.h"
#include "actors/adder.h"
#include "actors/cockpit.h"
#include "actors/environment_loop.h"
#include "actors/intervention_adder.h"
#include "envsim/environment.h"

namespace col::actors {
namespace {

class NoWeights : public VariableClient {
 public:
  Result<std::optional<WeightSnapshot>> Poll() override { return std::optional<WeightSnapshot>(); }
  uint64_t newest_version() const override { return 0; }
};

// Drives slot 0's steps whose global count falls in [from, to) ranges, with a
// recognisable action.
class ScriptedCockpit : public Cockpit {
 public:
  explicit ScriptedCockpit(std::vector<std::pair<int, int>> spans) : spans_(std::move(spans)) {}
  bool PilotAction(std::span<const float> /*obs*/, std::span<float> action) override {
    bool drive = false;
    for (const auto& [from, to] : spans_) drive |= calls_ >= from && calls_ < to;
    ++calls_;
    if (!drive) return false;
    action[0] = kMain;
    action[1] = kLateral;
    return true;
  }
  const std::string& pilot() const override { return name_; }
  void Stepped(const CockpitStep& s) override {
    seen.push_back(s);
    if (s.by_pilot) ++pilot_steps;
  }
  static constexpr float kMain = 0.375f, kLateral = -0.625f;
  std::vector<CockpitStep> seen;
  int pilot_steps = 0;

 private:
  std::vector<std::pair<int, int>> spans_;
  int calls_ = 0;
  std::string name_ = "pilot-1";
};

struct Sent {
  std::vector<TransitionChunk> chunks;
  std::vector<Demonstration> demos;
  std::vector<EpisodeSummary> episodes;
};

TEST(InterventionTest, PilotStepsGoToTheExpertBufferAndEveryStepIsSentExactlyOnce) {
  auto env = envsim::MakeEnvironment("lunar-lander-continuous");
  ASSERT_TRUE(env.ok());
  const EnvironmentSpec spec = (*env)->spec();
  Sent run;
  ChunkAdder adder(0, spec, 1, AdderConfig{.chunk_steps = 16}, [&](TransitionChunk&& c) {
    run.chunks.push_back(std::move(c));
    return Status::Ok();
  });
  InterventionAdder interventions(0, spec, InterventionAdderConfig{.segment_steps = 20},
                                  [&](Demonstration&& d) {
                                    run.demos.push_back(std::move(d));
                                    return Status::Ok();
                                  });
  NoWeights weights;
  Actor actor(&weights, &adder, &interventions);
  std::vector<std::unique_ptr<envsim::Environment>> envs;
  envs.push_back(std::move(*env));
  // Gaussian noise: the pilot's steps must not get any.
  LoopConfig lc{.actor_id = 0, .seed = 7, .noise = {.kind = "gaussian", .sigma = 0.3f}};
  EnvironmentLoop loop(std::move(envs), &actor, lc,
                       [&](const EpisodeSummary& e) { run.episodes.push_back(e); });
  // Three takeovers: the first at the very start, one of 45 steps (more than a
  // segment) and one long enough to cross an episode's end (zero-thrust lander
  // episodes end within ~100 steps).
  ScriptedCockpit cockpit({{0, 5}, {30, 75}, {140, 400}});
  loop.set_cockpit(&cockpit);
  constexpr int kSteps = 600;
  for (int i = 0; i < kSteps; ++i) ASSERT_TRUE(loop.StepAll().ok());
  ASSERT_TRUE(actor.Flush().ok());

  // Every step went out once: to the agent buffer or to the expert buffer.
  uint64_t agent = 0, expert = 0;
  for (const auto& c : run.chunks) agent += c.num_steps();
  for (const auto& d : run.demos) expert += d.episode().num_steps();
  EXPECT_EQ(agent + expert, static_cast<uint64_t>(kSteps));
  EXPECT_EQ(expert, static_cast<uint64_t>(cockpit.pilot_steps));
  EXPECT_EQ(loop.intervention_steps(), static_cast<uint64_t>(cockpit.pilot_steps));
  EXPECT_EQ(interventions.steps_sent(), expert);
  EXPECT_EQ(adder.steps_sent(), agent);
  EXPECT_EQ(5 + 45 + 260, cockpit.pilot_steps);

  // Per episode, the chunks' and segments' ranges tile [0, length) without overlap.
  std::map<uint64_t, std::vector<int>> covered;  // episode -> times each step was sent
  auto cover = [&](uint64_t episode, uint32_t first, uint32_t n) {
    auto& v = covered[episode];
    if (v.size() < first + n) v.resize(first + n, 0);
    for (uint32_t k = first; k < first + n; ++k) ++v[k];
  };
  for (const auto& c : run.chunks) {
    cover(c.episode_id(), c.first_step(), c.num_steps());
    for (uint32_t k = 0; k < c.num_steps(); ++k) {
      EXPECT_FALSE(c.action(2 * k) == ScriptedCockpit::kMain &&
                   c.action(2 * k + 1) == ScriptedCockpit::kLateral)
          << "a pilot step in an agent chunk";
    }
  }
  for (const auto& d : run.demos) {
    EXPECT_EQ(d.source(), "human:pilot-1");
    EXPECT_EQ(d.actor_id(), 0u);
    EXPECT_EQ(d.env().name(), spec.name);
    cover(d.episode_id(), d.first_step(), d.episode().num_steps());
    EXPECT_LE(d.episode().num_steps(), 20u);
    for (uint32_t k = 0; k < d.episode().num_steps(); ++k) {
      EXPECT_EQ(d.episode().action(2 * k), ScriptedCockpit::kMain) << "noise on a pilot step";
      EXPECT_EQ(d.episode().action(2 * k + 1), ScriptedCockpit::kLateral);
    }
  }
  ASSERT_GE(run.episodes.size(), 3u);
  uint64_t summed_interventions = 0, summed_steps = 0;
  for (const EpisodeSummary& e : run.episodes) {
    SCOPED_TRACE("episode " + std::to_string(e.episode_id()));
    const auto& v = covered[e.episode_id()];
    ASSERT_EQ(v.size(), e.length());
    for (size_t k = 0; k < v.size(); ++k) ASSERT_EQ(v[k], 1) << "step " << k;
    summed_interventions += e.interventions();
    summed_steps += e.intervention_steps();
  }
  // Episode 0 starts with a takeover and has the second; the long one spans an
  // episode end, so it counts in each episode it touches.
  EXPECT_EQ(run.episodes[0].interventions(), 2u);
  EXPECT_GE(loop.interventions(), 4u);
  EXPECT_LE(summed_interventions, loop.interventions());
  EXPECT_LE(summed_steps, loop.intervention_steps());

  // The cockpit saw every step of slot 0 with its index and who drove it.
  ASSERT_EQ(cockpit.seen.size(), static_cast<size_t>(kSteps));
  EXPECT_TRUE(cockpit.seen[0].by_pilot);
  EXPECT_EQ(cockpit.seen[0].index, 0u);
  EXPECT_FALSE(cockpit.seen[5].by_pilot);
  EXPECT_EQ(cockpit.seen[5].index, 5u);
}

TEST(InterventionAdderTest, SegmentsBreakAtGapsAnotherPilotAndEpisodeEnds) {
  EnvironmentSpec spec;
  spec.name = "test-env";
  spec.obs_dim = 1;
  spec.action_dim = 1;
  spec.action_low = {-1};
  spec.action_high = {1};
  spec.max_episode_steps = 100;
  std::vector<Demonstration> out;
  InterventionAdder a(3, spec, InterventionAdderConfig{.segment_steps = 4, .incarnation = 99},
                      [&](Demonstration&& d) {
                        out.push_back(std::move(d));
                        return Status::Ok();
                      });
  std::vector<float> obs{0}, next{1}, act{0.5f};
  auto add = [&](uint64_t episode, uint32_t index, const char* pilot, bool terminal = false) {
    Step s{obs, act, 1.0f, next, terminal, false, 7};
    ASSERT_TRUE(a.Add(episode, index, s, pilot).ok());
  };
  add(1, 10, "p");
  add(1, 11, "p");
  add(1, 13, "p");  // a gap: the policy drove step 12
  add(1, 14, "q");  // another pilot
  add(1, 15, "q", /*terminal=*/true);
  add(2, 0, "q");
  ASSERT_TRUE(a.Flush().ok());
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out[0].first_step(), 10u);
  EXPECT_EQ(out[0].episode().num_steps(), 2u);
  EXPECT_DOUBLE_EQ(out[0].episode().episode_return(), 2.0);
  EXPECT_EQ(out[0].incarnation(), 99u);
  EXPECT_EQ(out[0].actor_id(), 3u);
  EXPECT_EQ(out[1].first_step(), 13u);
  EXPECT_EQ(out[1].source(), "human:p");
  EXPECT_EQ(out[2].source(), "human:q");
  EXPECT_EQ(out[2].episode().num_steps(), 2u);
  EXPECT_TRUE(out[2].episode().terminal(1));
  EXPECT_EQ(out[3].episode_id(), 2u);
  EXPECT_EQ(a.steps_sent(), 6u);
  EXPECT_EQ(a.segments_sent(), 4u);
}

}  // namespace
}  // namespace col::actors
