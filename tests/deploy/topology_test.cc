// col-launch's topology builder: the children and their flags for a TrainConfig
// and col-launch's options, without starting anything.
#include "deploy/launch/topology.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "learner/col/config.h"

namespace col::launch {
namespace {

// The value after `flag` in `args`, or "<absent>".
std::string FlagValue(const std::vector<std::string>& args, const std::string& flag) {
  const auto it = std::find(args.begin(), args.end(), flag);
  if (it == args.end() || it + 1 == args.end()) return "<absent>";
  return *(it + 1);
}
bool Has(const std::vector<std::string>& args, const std::string& flag) {
  return std::find(args.begin(), args.end(), flag) != args.end();
}
const ChildSpec& Child(const Topology& t, const std::string& name) {
  for (const ChildSpec& c : t.children) {
    if (c.name == name) return c;
  }
  ADD_FAILURE() << "no child " << name;
  static const ChildSpec none;
  return none;
}
std::vector<std::string> Names(const Topology& t) {
  std::vector<std::string> names;
  for (const ChildSpec& c : t.children) names.push_back(c.name);
  return names;
}

class LaunchTopologyTest : public ::testing::Test {
 protected:
  LaunchTopologyTest() {
    train_.out = "/runs/a";
    train_.seed = 7;
    train_.demos = "/data/demos.pb";
    train_.num_envs = 4;
    train_.eval_every = 5000;
    train_.eval_episodes = 10;
    train_.eval_seed = 1000000;
    options_.actors = 2;
    options_.evaluators = 1;
    ctx_.bin_dir = "/opt/col/bin";
    ctx_.config_path = "/runs/a/config.toml";
    ctx_.log_level = "debug";
    ctx_.dds_domain = 17;
    ctx_.dds_profile = "local";
  }
  learner::TrainConfig train_;
  LaunchOptions options_;
  LaunchContext ctx_;
};

TEST_F(LaunchTopologyTest, TwoActorsAndAnEvaluator) {
  const Topology t = BuildTopology(train_, options_, ctx_);
  EXPECT_EQ(Names(t), (std::vector<std::string>{"col-replay", "col-learner", "col-actor-0",
                                                "col-actor-1", "col-evaluator-0"}));
  EXPECT_EQ(t.actor_names,
            (std::vector<std::string>{"col-actor-0", "col-actor-1", "col-evaluator-0"}));

  const ChildSpec& replay = Child(t, "col-replay");
  EXPECT_EQ(replay.binary, "/opt/col/bin/col-replay");
  EXPECT_EQ(replay.log_path, "/runs/a/logs/col-replay.log");
  // A crashed replay comes back from its checkpoint, without the one-topology check.
  EXPECT_TRUE(replay.restart_on_crash);
  EXPECT_TRUE(Has(replay.restart_args, "--restore"));
  EXPECT_EQ(FlagValue(replay.restart_args, "--exclusive-check-seconds"), "0");
  EXPECT_EQ(FlagValue(replay.restart_args, "--checkpoint"), "/runs/a/checkpoints/replay.ckpt");
  // Not the shared-memory port of the process it replaces (Fast DDS reuses it).
  EXPECT_EQ(FlagValue(replay.args, "--dds-profile"), "local");
  EXPECT_EQ(FlagValue(replay.restart_args, "--dds-profile"), "local-udp");
  // --log-level goes before the subcommand.
  ASSERT_GE(replay.args.size(), 3u);
  EXPECT_EQ(replay.args[0], "--log-level");
  EXPECT_EQ(replay.args[1], "debug");
  EXPECT_EQ(replay.args[2], "serve");
  EXPECT_EQ(FlagValue(replay.args, "--env"), train_.env);
  EXPECT_EQ(FlagValue(replay.args, "--seed"), "7");
  EXPECT_EQ(FlagValue(replay.args, "--selector"), "fixed_ratio");
  EXPECT_EQ(FlagValue(replay.args, "--demos"), "/data/demos.pb");
  EXPECT_EQ(FlagValue(replay.args, "--checkpoint"), "/runs/a/checkpoints/replay.ckpt");
  EXPECT_EQ(FlagValue(replay.args, "--checkpoint-seconds"), "60");
  EXPECT_TRUE(Has(replay.args, "--block-inserts"));
  EXPECT_FALSE(Has(replay.args, "--restore"));
  // The ratio the learner's schedule asks for: updates per env step x batch size.
  const double spi = train_.learner.updates_per_env_step * train_.learner.batch_size;
  EXPECT_EQ(std::stod(FlagValue(replay.args, "--samples-per-insert")), spi);

  const ChildSpec& learner = Child(t, "col-learner");
  EXPECT_EQ(learner.binary, "/opt/col/bin/col-learner");
  EXPECT_EQ(FlagValue(learner.args, "--config"), "/runs/a/config.toml");
  EXPECT_EQ(FlagValue(learner.args, "--out"), "/runs/a");
  EXPECT_EQ(FlagValue(learner.args, "--publish-every"), "50");
  EXPECT_EQ(FlagValue(learner.args, "--log-level"), "debug");
  EXPECT_EQ(FlagValue(learner.args, "--checkpoint-seconds"), "60");
  // A crashed learner resumes from its newest checkpoint.
  EXPECT_TRUE(learner.restart_on_crash);
  EXPECT_TRUE(Has(learner.restart_args, "--resume"));
  EXPECT_EQ(FlagValue(learner.restart_args, "--exclusive-check-seconds"), "0");
  EXPECT_EQ(FlagValue(learner.restart_args, "--dds-profile"), "local-udp");
  EXPECT_EQ(FlagValue(learner.restart_args, "--log-level"), "debug");

  for (int i = 0; i < 2; ++i) {
    const ChildSpec& a = Child(t, "col-actor-" + std::to_string(i));
    EXPECT_EQ(a.binary, "/opt/col/bin/col-actor");
    EXPECT_EQ(a.log_path, "/runs/a/logs/col-actor-" + std::to_string(i) + ".log");
    EXPECT_TRUE(a.restart_on_crash);
    EXPECT_EQ(a.max_restarts, 10);
    EXPECT_EQ(FlagValue(a.args, "--actor-id"), std::to_string(i));
    EXPECT_EQ(FlagValue(a.args, "--seed"), std::to_string(7000 + i));
    EXPECT_EQ(FlagValue(a.args, "--num-envs"), "4");
    EXPECT_EQ(FlagValue(a.args, "--noise"), train_.noise);
    EXPECT_FALSE(Has(a.args, "--eval"));
  }
  const ChildSpec& e = Child(t, "col-evaluator-0");
  EXPECT_EQ(e.binary, "/opt/col/bin/col-actor");
  EXPECT_TRUE(Has(e.args, "--eval"));
  EXPECT_EQ(FlagValue(e.args, "--actor-id"), "1000");
  EXPECT_EQ(FlagValue(e.args, "--eval-episodes"), "10");
  EXPECT_EQ(FlagValue(e.args, "--eval-seed"), "1000000");
  EXPECT_EQ(FlagValue(e.args, "--eval-every-updates"), std::to_string(EvalEveryUpdates(train_)));

  // Every child is on the run's domain and profile.
  for (const ChildSpec& c : t.children) {
    EXPECT_EQ(FlagValue(c.args, "--dds-domain"), "17") << c.name;
    EXPECT_EQ(FlagValue(c.args, "--dds-profile"), "local") << c.name;
    EXPECT_FALSE(Has(c.args, "--dds-profile-file")) << c.name;
    EXPECT_FALSE(Has(c.args, "--stats-seconds")) << c.name;  // each child's default
  }
}

TEST_F(LaunchTopologyTest, EvalEveryUpdatesFollowsTheUpdateRate) {
  train_.learner.updates_per_env_step = 0.5;
  train_.eval_every = 5000;
  EXPECT_EQ(EvalEveryUpdates(train_), 2500u);
  train_.eval_every = 1;
  EXPECT_EQ(EvalEveryUpdates(train_), 1u);  // at least one
}

TEST_F(LaunchTopologyTest, PerVariantPassesThePrioritizedSelector) {
  auto per = learner::VariantConfig("col-per");
  ASSERT_TRUE(per.ok()) << per.status().ToString();
  train_.learner = *per;
  train_.per_alpha = 0.6f;
  train_.per_epsilon = 0.001f;
  const Topology t = BuildTopology(train_, options_, ctx_);
  const ChildSpec& replay = Child(t, "col-replay");
  EXPECT_EQ(FlagValue(replay.args, "--selector"), "prioritized");
  EXPECT_FLOAT_EQ(std::stof(FlagValue(replay.args, "--per-alpha")), 0.6f);
  EXPECT_FLOAT_EQ(std::stof(FlagValue(replay.args, "--per-epsilon")), 0.001f);
  // An explicit selector wins over the variant's.
  train_.selector = "uniform";
  EXPECT_EQ(
      FlagValue(Child(BuildTopology(train_, options_, ctx_), "col-replay").args, "--selector"),
      "uniform");
}

// DAPG over DDS: the replay serves every row once through the queue and holds
// the actors a bounded lead ahead of the learner, the actors act with the
// Gaussian policy, and every iteration (one learner update of many episodes) is
// evaluated.
TEST_F(LaunchTopologyTest, DapgRunsOnPolicyThroughTheQueue) {
  train_.learner.variant = "dapg";
  train_.noise = "policy";
  train_.num_envs = 1;
  const Topology t = BuildTopology(train_, options_, ctx_);
  const ChildSpec& replay = Child(t, "col-replay");
  EXPECT_EQ(FlagValue(replay.args, "--selector"), "queue");
  // Every row sampled once; the actors held 1000 rows ahead of the learner.
  EXPECT_EQ(FlagValue(replay.args, "--samples-per-insert"), "1");
  EXPECT_EQ(FlagValue(replay.args, "--min-size"), "1");
  EXPECT_EQ(FlagValue(replay.args, "--error-buffer"), "1000");
  EXPECT_TRUE(Has(replay.args, "--block-inserts"));
  EXPECT_EQ(FlagValue(replay.restart_args, "--error-buffer"), "1000");
  EXPECT_EQ(FlagValue(replay.args, "--demos"), "/data/demos.pb");
  for (int i = 0; i < 2; ++i) {
    const ChildSpec& a = Child(t, "col-actor-" + std::to_string(i));
    EXPECT_EQ(FlagValue(a.args, "--noise"), "policy");
    EXPECT_EQ(FlagValue(a.args, "--num-envs"), "1");
  }
  EXPECT_EQ(EvalEveryUpdates(train_), 1u);
  EXPECT_EQ(FlagValue(Child(t, "col-evaluator-0").args, "--eval-every-updates"), "1");
}

TEST_F(LaunchTopologyTest, StatsSecondsReachesEveryChild) {
  options_.stats_seconds = 0.5;
  options_.evaluators = 2;
  const Topology t = BuildTopology(train_, options_, ctx_);
  ASSERT_EQ(t.children.size(), 6u);
  for (const ChildSpec& c : t.children) {
    EXPECT_EQ(FlagValue(c.args, "--stats-seconds"), "0.5") << c.name;
  }
}

TEST_F(LaunchTopologyTest, ResumeRestoresTheReplayAndResumesTheLearner) {
  train_.resume = true;
  train_.demos.clear();
  const Topology t = BuildTopology(train_, options_, ctx_);
  EXPECT_TRUE(Has(Child(t, "col-replay").args, "--restore"));
  EXPECT_FALSE(Has(Child(t, "col-replay").args, "--demos"));
  EXPECT_TRUE(Has(Child(t, "col-learner").args, "--resume"));
}

TEST_F(LaunchTopologyTest, DiscoveryServerStartsFirstAndEveryoneUsesItsProfile) {
  ctx_.discovery_server =
      ChildSpec{"discovery-server", "/usr/bin/fast-discovery-server", {}, "", false, 0};
  ctx_.dds_profile = "discovery-server";
  ctx_.dds_profile_file = "/runs/a/dds/discovery-server.xml";
  options_.actors = 1;
  options_.evaluators = 0;
  const Topology t = BuildTopology(train_, options_, ctx_);
  EXPECT_EQ(Names(t), (std::vector<std::string>{"discovery-server", "col-replay", "col-learner",
                                                "col-actor-0"}));
  EXPECT_EQ(t.actor_names, (std::vector<std::string>{"col-actor-0"}));
  for (size_t i = 1; i < t.children.size(); ++i) {
    EXPECT_EQ(FlagValue(t.children[i].args, "--dds-profile"), "discovery-server");
    EXPECT_EQ(FlagValue(t.children[i].args, "--dds-profile-file"),
              "/runs/a/dds/discovery-server.xml");
  }
}

TEST_F(LaunchTopologyTest, EveryChildObeysOnlyTheLauncher) {
  ctx_.launcher_guid = "01.0f.aa.bb.cc.dd.00.00.01.00.00.00";
  const Topology t = BuildTopology(train_, options_, ctx_);
  ASSERT_EQ(t.children.size(), 5u);
  for (const ChildSpec& c : t.children) {
    EXPECT_EQ(FlagValue(c.args, "--control-from"), ctx_.launcher_guid) << c.name;
  }
  // The launcher, not the learner, tells the others to stop.
  EXPECT_TRUE(Has(Child(t, "col-learner").args, "--no-shutdown-at-end"));
}

TEST_F(LaunchTopologyTest, WithoutALauncherIdentityNoControlFlag) {
  const Topology t = BuildTopology(train_, options_, ctx_);
  for (const ChildSpec& c : t.children) EXPECT_FALSE(Has(c.args, "--control-from")) << c.name;
  EXPECT_FALSE(Has(Child(t, "col-learner").args, "--no-shutdown-at-end"));
}

TEST_F(LaunchTopologyTest, SecuredEveryChildGetsItsRolesIdentity) {
  ctx_.security_root = "/etc/col/creds";
  options_.evaluators = 2;
  const Topology t = BuildTopology(train_, options_, ctx_);
  EXPECT_EQ(FlagValue(Child(t, "col-replay").args, "--security"), "/etc/col/creds/replay");
  EXPECT_EQ(FlagValue(Child(t, "col-learner").args, "--security"), "/etc/col/creds/learner");
  EXPECT_EQ(FlagValue(Child(t, "col-actor-0").args, "--security"), "/etc/col/creds/actor-0");
  EXPECT_EQ(FlagValue(Child(t, "col-actor-1").args, "--security"), "/etc/col/creds/actor-1");
  EXPECT_EQ(FlagValue(Child(t, "col-evaluator-0").args, "--security"),
            "/etc/col/creds/evaluator-0");
  EXPECT_EQ(FlagValue(Child(t, "col-evaluator-1").args, "--security"),
            "/etc/col/creds/evaluator-1");
  ctx_.security_root.clear();
  for (const ChildSpec& c : BuildTopology(train_, options_, ctx_).children) {
    EXPECT_FALSE(Has(c.args, "--security")) << c.name;
  }
}

}  // namespace
}  // namespace col::launch
