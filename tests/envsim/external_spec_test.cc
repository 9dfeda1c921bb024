#include "envsim/external_spec.h"

#include <gtest/gtest.h>

#include "envsim/environment.h"

namespace col::envsim {
namespace {

TEST(ExternalSpecTest, NameRoundTripsThroughTheSpec) {
  Result<std::string> name = ExternalEnvName("point-mass", 4, 2, {-1, -1}, {1, 1}, 100);
  ASSERT_TRUE(name.ok()) << name.status().ToString();
  EXPECT_EQ(*name, "external:point-mass:obs=4:act=2:low=-1:high=1:steps=100");
  Result<EnvironmentSpec> spec = EnvironmentSpecFor(*name);
  ASSERT_TRUE(spec.ok()) << spec.status().ToString();
  EXPECT_EQ(spec->name, *name);
  EXPECT_EQ(spec->obs_dim, 4);
  EXPECT_EQ(spec->action_dim, 2);
  EXPECT_EQ(spec->action_low, (std::vector<float>{-1, -1}));
  EXPECT_EQ(spec->action_high, (std::vector<float>{1, 1}));
  EXPECT_EQ(spec->max_episode_steps, 100);
}

TEST(ExternalSpecTest, PerDimensionBoundsKeepTheirValues) {
  Result<std::string> name = ExternalEnvName("arm", 3, 2, {-0.5f, 0.1f}, {0.25f, 2.0f}, 7);
  ASSERT_TRUE(name.ok()) << name.status().ToString();
  EXPECT_EQ(*name, "external:arm:obs=3:act=2:low=-0.5,0.1:high=0.25,2:steps=7");
  Result<EnvironmentSpec> spec = ParseExternalEnvName(*name);
  ASSERT_TRUE(spec.ok());
  EXPECT_EQ(spec->action_low, (std::vector<float>{-0.5f, 0.1f}));
  EXPECT_EQ(spec->action_high, (std::vector<float>{0.25f, 2.0f}));
}

TEST(ExternalSpecTest, BadNamesAreRefusedWithTheBadPart) {
  const auto message = [](const std::string& name) {
    return ParseExternalEnvName(name).status().message();
  };
  EXPECT_NE(message("external::obs=1:act=1:low=-1:high=1:steps=5").find("label is empty"),
            std::string::npos);
  EXPECT_NE(message("external:a:obs=x:act=1:low=-1:high=1:steps=5").find("obs: 'x'"),
            std::string::npos);
  EXPECT_NE(message("external:a:obs=2:act=1:low=nan:high=1:steps=5").find("low: 'nan'"),
            std::string::npos);
  EXPECT_NE(message("external:a:obs=2:act=2:low=-1,0,1:high=1:steps=5").find("action bounds"),
            std::string::npos);
  EXPECT_NE(message("external:a:obs=2:act=1:low=1:high=-1:steps=5").find("low < high"),
            std::string::npos);
  EXPECT_NE(message("external:a:obs=2:act=1:low=-1:high=1").find("needs"), std::string::npos);
  EXPECT_NE(message("external:a:obs=2:act=1:low=-1:high=1:steps=5:color=red").find("color"),
            std::string::npos);
  EXPECT_FALSE(ExternalEnvName("a:b", 1, 1, {-1}, {1}, 5).ok());
}

TEST(ExternalSpecTest, MakeEnvironmentRefusesAnExternalName) {
  auto env = MakeEnvironment("external:a:obs=2:act=1:low=-1:high=1:steps=5");
  ASSERT_FALSE(env.ok());
  EXPECT_EQ(env.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(env.status().message().find("col.RemoteActor"), std::string::npos);
  // Registered names still give their spec.
  Result<EnvironmentSpec> lander = EnvironmentSpecFor("LunarLanderContinuous-v2");
  ASSERT_TRUE(lander.ok());
  EXPECT_EQ(lander->name, "lunar-lander-continuous");
  EXPECT_EQ(EnvironmentSpecFor("no-such-env").status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace col::envsim
