// The scripted pilot lands quadrotor-landing under gusts: reward >= 0.64 in at
// least 90 % of episodes over seeds 0-199 (the documented target), from the
// camera, from position only and with normalised camera features; its
// demonstrations round-trip through a demonstration file.
#include "envsim/quadrotor_expert.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "envsim/demo_file.h"

namespace col::envsim {
namespace {

struct Tally {
  int episodes = 0;
  int success = 0;  // reward >= 0.64
  int landed = 0;   // END_LANDED
  double reward_sum = 0.0;
  double steps_sum = 0.0;
  std::map<int, int> ends;
};

Tally Evaluate(const QuadrotorConfig& env_config, const QuadrotorExpertConfig& expert_config,
               uint64_t first_seed, int episodes) {
  QuadrotorLanding env(env_config);
  std::unique_ptr<Expert> expert = MakeQuadrotorExpert(env_config, expert_config);
  Tally t;
  for (int i = 0; i < episodes; ++i) {
    Result<DemoEpisode> e = RecordEpisode(env, *expert, first_seed + static_cast<uint64_t>(i));
    EXPECT_TRUE(e.ok()) << e.status().ToString();
    if (!e.ok()) continue;
    const double reward = e->reward(static_cast<int>(e->num_steps()) - 1);
    ++t.episodes;
    t.success += reward >= 0.64 ? 1 : 0;
    t.landed += e->end() == END_LANDED ? 1 : 0;
    t.reward_sum += reward;
    t.steps_sum += e->num_steps();
    ++t.ends[e->end()];
  }
  return t;
}

void Print(const char* name, const Tally& t) {
  std::printf(
      "%s: %d episodes, success (reward >= 0.64) %d, landed %d, mean reward %.4f, "
      "mean steps %.1f; ends:",
      name, t.episodes, t.success, t.landed, t.reward_sum / t.episodes, t.steps_sum / t.episodes);
  for (const auto& [end, n] : t.ends) std::printf(" %s=%d", EndReason_Name(end).c_str(), n);
  std::printf("\n");
}

TEST(QuadrotorExpert, LandsNinetyPercentOfSeeds0To199) {
  const Tally t = Evaluate(QuadrotorConfig{}, QuadrotorExpertConfig{}, 0, 200);
  Print("seeds 0-199", t);
  ASSERT_EQ(t.episodes, 200);
  EXPECT_GE(t.success, 180);
  EXPECT_GE(t.landed, 180);
}

TEST(QuadrotorExpert, PositionOnlyPilotAlsoLands) {
  QuadrotorExpertConfig c;
  c.use_camera = false;
  const Tally t = Evaluate(QuadrotorConfig{}, c, 0, 50);
  Print("position only, seeds 0-49", t);
  EXPECT_GE(t.success, 45);
}

TEST(QuadrotorExpert, WorksWithNormalizedCameraFeatures) {
  QuadrotorConfig env;
  env.normalized_camera = true;
  const Tally t = Evaluate(env, QuadrotorExpertConfig{}, 0, 50);
  Print("normalized camera, seeds 0-49", t);
  EXPECT_GE(t.success, 45);
}

TEST(QuadrotorExpert, WithoutGustsEveryEpisodeLands) {
  QuadrotorConfig env;
  env.gust_start_probability = 0.0;
  const Tally t = Evaluate(env, QuadrotorExpertConfig{}, 1000, 50);
  Print("no gusts, seeds 1000-1049", t);
  EXPECT_EQ(t.landed, 50);
  EXPECT_EQ(t.success, 50);
}

TEST(QuadrotorExpert, DemonstrationsRoundTripThroughADemoFile) {
  QuadrotorLanding env;
  std::unique_ptr<Expert> expert = MakeQuadrotorExpert();
  std::vector<DemoEpisode> episodes;
  DemoFileHeader header;
  *header.mutable_env() = env.spec().ToProto();
  header.set_source(DEMO_SOURCE_SCRIPTED);
  header.set_expert("heuristic");
  for (uint64_t seed = 0; seed < 5; ++seed) {
    Result<DemoEpisode> e = RecordEpisode(env, *expert, seed);
    ASSERT_TRUE(e.ok()) << e.status().ToString();
    EXPECT_EQ(e->end(), END_LANDED);
    EXPECT_TRUE(e->terminal(static_cast<int>(e->num_steps()) - 1));
    header.add_seeds(seed);
    episodes.push_back(*std::move(e));
  }
  const std::string path =
      ::testing::TempDir() + "quadrotor_demos_" + std::to_string(::getpid()) + ".pb";
  ASSERT_TRUE(WriteDemoFile(path, header, episodes).ok());
  Result<DemoFile> f = ReadDemoFile(path, &env.spec());
  std::remove(path.c_str());
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  ASSERT_EQ(f->episodes.size(), 5u);
  EXPECT_EQ(f->episodes[4].SerializeAsString(), episodes[4].SerializeAsString());
  EXPECT_EQ(f->header.env().obs_dim(), 15u);
}

TEST(QuadrotorExpert, RepeatsItselfForASeed) {
  const QuadrotorConfig env_config;
  QuadrotorLanding env(env_config);
  std::unique_ptr<Expert> expert = MakeQuadrotorExpert();
  Result<DemoEpisode> a = RecordEpisode(env, *expert, 7);
  Result<DemoEpisode> b = RecordEpisode(env, *expert, 7);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->SerializeAsString(), b->SerializeAsString());
}

}  // namespace
}  // namespace col::envsim
