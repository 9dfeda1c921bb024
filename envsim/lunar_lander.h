// LunarLanderContinuous-v2 (gym 0.15-0.21) ported to Box2D 2.4.1: same constants,
// RNG draw order, reward, termination and 1000-step time limit as the spec in
// shared/reference/lunar_lander/SPEC.md. A LunarLander is not thread-safe: one owner.
// Instances share no state (each owns its b2World and contact listener).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>

#include "envsim/environment.h"

namespace col::envsim {

inline constexpr char kLunarLanderName[] = "lunar-lander-continuous";
inline constexpr char kLunarLanderSparseName[] = "lunar-lander-continuous-sparse";
inline constexpr char kLunarLanderGymId[] = "LunarLanderContinuous-v2";

struct LunarLanderConfig {
  // Sparse reward: 0 on every step but the last, which carries the whole episode
  // return (terminal or time limit). The return is the same as the dense one.
  bool sparse = false;
  // Steps after which the episode is truncated (gym's TimeLimit wrapper).
  int max_episode_steps = 1000;
};

// What reset() drew, for checking against the reference (reset_info.csv).
struct LunarLanderResetInfo {
  std::array<double, 12> height_raw{};  // the 12 U(0, H/2) draws, before the pad overwrite
  std::array<double, 11> smooth_y{};    // terrain vertex heights
  double force_x = 0.0;                 // initial force, acting during the reset step
  double force_y = 0.0;
  double shaping = 0.0;  // shaping after the reset step (prev_shaping)
};

// Raw Box2D state after the latest step (traj_seed0_raw_box2d.csv's columns).
struct LunarLanderState {
  double lander_x = 0, lander_y = 0, lander_angle = 0;  // body origin (m) and angle (rad)
  double lander_vx = 0, lander_vy = 0, lander_w = 0;    // centre-of-mass velocity, rad/s
  double leg_x[2] = {0, 0}, leg_y[2] = {0, 0}, leg_angle[2] = {0, 0};  // legs[0] is the +x leg
  bool awake = true;                     // the lander body is awake (asleep = landed)
  bool game_over = false;                // the lander body touched the ground
  bool leg_contact[2] = {false, false};  // gym's ground_contact flags
  double shaping = 0;                    // shaping of the latest step (prev_shaping)
  int steps = 0;                         // env steps since reset (the reset step is not counted)
};

class LunarLander final : public Environment {
 public:
  explicit LunarLander(const LunarLanderConfig& config = {});
  ~LunarLander() override;
  LunarLander(const LunarLander&) = delete;
  LunarLander& operator=(const LunarLander&) = delete;

  const EnvironmentSpec& spec() const override { return spec_; }
  void Reset(uint64_t seed, std::span<float> obs) override;
  StepResult Step(std::span<const float> action, std::span<float> obs) override;

  const LunarLanderResetInfo& reset_info() const { return reset_info_; }
  LunarLanderState state() const;

 private:
  struct Physics;  // the b2World and its bodies; keeps Box2D out of this header

  // One gym step (engines, world step, observation, reward) without the time
  // limit; returns the gym reward in double.
  double PhysicsStep(float a0, float a1, std::span<float> obs, bool* done, EndReason* end);

  LunarLanderConfig config_;
  EnvironmentSpec spec_;
  std::unique_ptr<Physics> physics_;
  LunarLanderResetInfo reset_info_;
  double episode_return_ = 0.0;  // accumulated in double, for the sparse variant
  int steps_ = 0;
  bool has_prev_shaping_ = false;
  double prev_shaping_ = 0.0;
};

}  // namespace col::envsim
