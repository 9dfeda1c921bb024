#include "envsim/lunar_lander.h"

#include <box2d/box2d.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <optional>

#include "envsim/gym_rng.h"

namespace col::envsim {
namespace {

// Plausibility bounds (EnvironmentSpec), measured by tests/envsim/plausibility_test.cc:
// max |obs| 5.15 (random) / 1.53 (heuristic) / 14.4 (actions held at the box's
// corners); max |reward| 100 dense, 483 sparse (its whole return at the end).
// The observation bound is physical, not typical: an early policy that holds the
// main engine and balances climbs for the whole episode (obs[1] 100.3 was seen in
// a real run, refused by the first bound, 100). Box2D moves a body at most 2 m
// and turns it at most pi/2 per step, so in 1,000 steps |obs[1]| <= 2013 m / 6.67
// = 302, |obs[2]|, |obs[3]| <= 20, |obs[4]| (the angle) <= 1571, |obs[5]| <= 31.4.
constexpr float kObsAbsMax = 1e4f;
constexpr float kRewardAbsMax = 1e4f;

// SPEC.md §1. Python evaluates these in double; the expressions below keep its
// operation order so every double rounds the same way.
constexpr double kScale = 30.0;
constexpr double kFps = 50.0;
constexpr double kW = 600.0 / kScale;  // 20
constexpr double kH = 400.0 / kScale;  // 13.333...
constexpr double kHelipadY = kH / 4;
constexpr double kMainEnginePower = 13.0;
constexpr double kSideEnginePower = 0.6;
constexpr double kInitialRandom = 1000.0;
constexpr double kLegAway = 20.0, kLegDown = 18.0, kLegW = 2.0, kLegH = 8.0;
constexpr double kLegSpringTorque = 40.0;
constexpr double kSideEngineHeight = 14.0, kSideEngineAway = 12.0;
constexpr int kChunks = 11;
constexpr int kVelocityIterations = 6 * 30, kPositionIterations = 2 * 30;
constexpr double kLanderPoly[6][2] = {{-14, 17}, {-17, 0}, {-17, -10},
                                      {17, -10}, {17, 0},  {14, 17}};

// Box2D 2.3's mass data (SPEC.md §3/§13): 2.4.1 integrates polygons about a
// different reference point and differs in the last bits.
constexpr uint32_t kLanderMassBits = 0x409a2222, kLanderCenterYBits = 0x3dcf7a25,
                   kLanderInertiaBits = 0x3f555420;
constexpr uint32_t kLegMassBits = 0x3d91a2b5, kLegInertiaBits = 0x3aeabe36;

constexpr uint16_t kGroundCategory = 0x0001, kLanderCategory = 0x0010, kLegCategory = 0x0020;

// pybox2d converts Python floats to float32 when they enter Box2D; so does this.
b2Vec2 F32(double x, double y) { return b2Vec2(static_cast<float>(x), static_cast<float>(y)); }

EnvironmentSpec LanderSpec(const LunarLanderConfig& c) {
  EnvironmentSpec s;
  s.name = c.sparse ? kLunarLanderSparseName : kLunarLanderName;
  s.obs_dim = 8;
  s.action_dim = 2;
  s.action_low = {-1.0f, -1.0f};
  s.action_high = {1.0f, 1.0f};
  s.max_episode_steps = c.max_episode_steps;
  s.steps_per_second = kFps;
  s.obs_abs_max = kObsAbsMax;
  s.reward_abs_max = kRewardAbsMax;
  return s;
}

}  // namespace

// The Box2D world of one episode and the contact flags gym's ContactDetector keeps.
struct LunarLander::Physics : public b2ContactListener {
  NumpyRandomState rng = NumpyRandomState::FromLegacySeed(0);
  // Constructed anew in place on every Reset (emplace), so the ~100 KB world is
  // not returned to and re-fetched from the heap each episode.
  std::optional<b2World> world;
  b2Body* lander = nullptr;
  b2Body* legs[2] = {nullptr, nullptr};
  bool game_over = false;
  bool leg_contact[2] = {false, false};  // booleans, not counters (SPEC.md §5)
  bool done = true;

  bool Involves(b2Contact* c, const b2Body* body) const {
    return c->GetFixtureA()->GetBody() == body || c->GetFixtureB()->GetBody() == body;
  }
  void BeginContact(b2Contact* c) override {
    if (Involves(c, lander)) game_over = true;
    for (int i = 0; i < 2; ++i) {
      if (Involves(c, legs[i])) leg_contact[i] = true;
    }
  }
  void EndContact(b2Contact* c) override {
    for (int i = 0; i < 2; ++i) {
      if (Involves(c, legs[i])) leg_contact[i] = false;
    }
  }
};

LunarLander::LunarLander(const LunarLanderConfig& config)
    : config_(config), spec_(LanderSpec(config)), physics_(std::make_unique<Physics>()) {}

LunarLander::~LunarLander() {
  if (physics_->world) physics_->world->SetContactListener(nullptr);
}

void LunarLander::Reset(uint64_t seed, std::span<float> obs) {
  COL_CHECK(obs.size() == 8);
  Physics& p = *physics_;
  p.rng = NumpyRandomState::FromGymSeed(seed);
  // A fresh world per episode: gym 0.21 reuses one, which makes an episode depend
  // on earlier ones (broad-phase proxy ids, contact order; SPEC.md §11). The
  // reference data was made with a fresh env per seed, which this reproduces.
  if (p.world) p.world->SetContactListener(nullptr);
  p.world.emplace(b2Vec2(0.0f, -10.0f));
  p.world->SetContactListener(&p);
  p.game_over = false;
  p.leg_contact[0] = p.leg_contact[1] = false;
  has_prev_shaping_ = false;
  episode_return_ = 0.0;
  steps_ = 0;

  // Terrain (SPEC.md §3.3).
  std::array<double, kChunks + 1>& h = reset_info_.height_raw;
  for (double& v : h) v = p.rng.Uniform(0.0, kH / 2);
  double chunk_x[kChunks];
  for (int i = 0; i < kChunks; ++i) chunk_x[i] = kW / (kChunks - 1) * i;
  std::array<double, kChunks + 1> height = h;
  for (int i = kChunks / 2 - 2; i <= kChunks / 2 + 2; ++i) height[i] = kHelipadY;
  std::array<double, kChunks>& smooth_y = reset_info_.smooth_y;
  for (int i = 0; i < kChunks; ++i) {
    const double prev = height[i == 0 ? kChunks : i - 1];  // Python's height[-1]
    smooth_y[i] = 0.33 * (prev + height[i] + height[i + 1]);
  }

  b2BodyDef moon_def;
  b2Body* moon = p.world->CreateBody(&moon_def);
  {
    b2EdgeShape base;
    base.SetTwoSided(F32(0, 0), F32(kW, 0));
    b2FixtureDef fd;
    fd.shape = &base;
    moon->CreateFixture(&fd);  // gym's default fixture: friction 0.2, density 0
  }
  for (int i = 0; i < kChunks - 1; ++i) {
    b2EdgeShape edge;
    edge.SetTwoSided(F32(chunk_x[i], smooth_y[i]), F32(chunk_x[i + 1], smooth_y[i + 1]));
    b2FixtureDef fd;
    fd.shape = &edge;
    fd.density = 0.0f;
    fd.friction = 0.1f;
    moon->CreateFixture(&fd);
  }

  // Lander (SPEC.md §3.4).
  const double initial_y = kH;
  b2BodyDef lander_def;
  lander_def.type = b2_dynamicBody;
  lander_def.position = F32(kW / 2, initial_y);
  lander_def.angle = 0.0f;
  p.lander = p.world->CreateBody(&lander_def);
  {
    b2Vec2 pts[6];
    for (int i = 0; i < 6; ++i)
      pts[i] = F32(kLanderPoly[i][0] / kScale, kLanderPoly[i][1] / kScale);
    b2PolygonShape poly;
    poly.Set(pts, 6);
    b2FixtureDef fd;
    fd.shape = &poly;
    fd.density = 5.0f;
    fd.friction = 0.1f;
    fd.restitution = 0.0f;
    fd.filter.categoryBits = kLanderCategory;
    fd.filter.maskBits = kGroundCategory;
    p.lander->CreateFixture(&fd);
    b2MassData md;
    md.mass = std::bit_cast<float>(kLanderMassBits);
    md.center = b2Vec2(0.0f, std::bit_cast<float>(kLanderCenterYBits));
    md.I = std::bit_cast<float>(kLanderInertiaBits);  // about the body origin
    p.lander->SetMassData(&md);
  }
  reset_info_.force_x = p.rng.Uniform(-kInitialRandom, kInitialRandom);
  reset_info_.force_y = p.rng.Uniform(-kInitialRandom, kInitialRandom);
  p.lander->ApplyForceToCenter(F32(reset_info_.force_x, reset_info_.force_y), true);

  // Legs (SPEC.md §3.6): legs[0] has i = -1 and sits on the +x side.
  for (int k = 0; k < 2; ++k) {
    const int i = k == 0 ? -1 : +1;
    b2BodyDef leg_def;
    leg_def.type = b2_dynamicBody;
    leg_def.position = F32(kW / 2 - i * kLegAway / kScale, initial_y);
    leg_def.angle = static_cast<float>(i * 0.05);
    b2Body* leg = p.world->CreateBody(&leg_def);
    b2PolygonShape box;
    box.SetAsBox(static_cast<float>(kLegW / kScale), static_cast<float>(kLegH / kScale));
    b2FixtureDef fd;
    fd.shape = &box;
    fd.density = 1.0f;
    fd.restitution = 0.0f;  // friction stays at the default 0.2, as in gym
    fd.filter.categoryBits = kLegCategory;
    fd.filter.maskBits = kGroundCategory;
    leg->CreateFixture(&fd);
    b2MassData md;
    md.mass = std::bit_cast<float>(kLegMassBits);
    md.center = b2Vec2(0.0f, 0.0f);
    md.I = std::bit_cast<float>(kLegInertiaBits);
    leg->SetMassData(&md);

    b2RevoluteJointDef rjd;
    rjd.bodyA = p.lander;
    rjd.bodyB = leg;
    rjd.localAnchorA = b2Vec2(0.0f, 0.0f);
    rjd.localAnchorB = F32(i * kLegAway / kScale, kLegDown / kScale);
    // pybox2d sets referenceAngle = bodyB.angle - bodyA.angle; the C++ default is 0.
    rjd.referenceAngle = leg->GetAngle() - p.lander->GetAngle();
    rjd.enableMotor = true;
    rjd.enableLimit = true;
    rjd.maxMotorTorque = static_cast<float>(kLegSpringTorque);
    rjd.motorSpeed = static_cast<float>(+0.3 * i);
    if (i == -1) {
      rjd.lowerAngle = static_cast<float>(+0.9 - 0.5);
      rjd.upperAngle = static_cast<float>(+0.9);
    } else {
      rjd.lowerAngle = static_cast<float>(-0.9);
      rjd.upperAngle = static_cast<float>(-0.9 + 0.5);
    }
    p.world->CreateJoint(&rjd);
    p.legs[k] = leg;
  }

  // gym's reset ends with step([0, 0]): it applies the initial force and sets
  // prev_shaping; its reward is discarded and the time limit does not count it.
  bool done = false;
  EndReason end = END_UNSPECIFIED;
  PhysicsStep(0.0f, 0.0f, obs, &done, &end);
  reset_info_.shaping = prev_shaping_;
  p.done = done;
}

double LunarLander::PhysicsStep(float a0, float a1, std::span<float> obs, bool* done,
                                EndReason* end) {
  Physics& p = *physics_;
  b2Body* lander = p.lander;
  // The action is clipped and cast to float32 before any threshold (SPEC.md §4.1);
  // from here on numpy 1.x computes in double.
  a0 = std::clamp(a0, -1.0f, 1.0f);
  a1 = std::clamp(a1, -1.0f, 1.0f);

  const double angle = lander->GetAngle();
  const double tip[2] = {std::sin(angle), std::cos(angle)};
  const double side[2] = {-tip[1], tip[0]};
  const double d0 = p.rng.Uniform(-1.0, +1.0) / kScale;
  const double d1 = p.rng.Uniform(-1.0, +1.0) / kScale;

  double m_power = 0.0;
  if (a0 > 0.0f) {
    m_power = (static_cast<double>(std::clamp(a0, 0.0f, 1.0f)) + 1.0) * 0.5;
    const double ox = tip[0] * (4 / kScale + 2 * d0) + side[0] * d1;
    const double oy = -tip[1] * (4 / kScale + 2 * d0) - side[1] * d1;
    const b2Vec2 pos = lander->GetPosition();
    const double px = pos.x + ox, py = pos.y + oy;
    lander->ApplyLinearImpulse(
        F32(-ox * kMainEnginePower * m_power, -oy * kMainEnginePower * m_power), F32(px, py), true);
  }
  double s_power = 0.0;
  if (std::fabs(a1) > 0.5f) {
    const double direction = a1 > 0.0f ? 1.0 : -1.0;
    s_power = std::clamp(std::fabs(a1), 0.5f, 1.0f);
    const double q = 3 * d1 + direction * kSideEngineAway / kScale;
    const double ox = tip[0] * d0 + side[0] * q;
    const double oy = -tip[1] * d0 - side[1] * q;
    const b2Vec2 pos = lander->GetPosition();
    // gym's quirk: 17 in x, SIDE_ENGINE_HEIGHT (14) in y.
    const double px = pos.x + ox - tip[0] * 17 / kScale;
    const double py = pos.y + oy + tip[1] * kSideEngineHeight / kScale;
    lander->ApplyLinearImpulse(
        F32(-ox * kSideEnginePower * s_power, -oy * kSideEnginePower * s_power), F32(px, py), true);
  }
  // Particles are cosmetic (bit-identical trajectories without them, SPEC.md §4.3);
  // their dispersion draws were consumed above.

  p.world->Step(static_cast<float>(1.0 / kFps), kVelocityIterations, kPositionIterations);

  const b2Vec2 pos = lander->GetPosition();
  const b2Vec2 vel = lander->GetLinearVelocity();
  double s[8];
  s[0] = (pos.x - kW / 2) / (kW / 2);
  s[1] = (pos.y - (kHelipadY + kLegDown / kScale)) / (kH / 2);
  s[2] = vel.x * (kW / 2) / kFps;
  s[3] = vel.y * (kH / 2) / kFps;
  s[4] = lander->GetAngle();
  s[5] = 20.0 * lander->GetAngularVelocity() / kFps;
  s[6] = p.leg_contact[0] ? 1.0 : 0.0;
  s[7] = p.leg_contact[1] ? 1.0 : 0.0;
  for (int i = 0; i < 8; ++i) obs[i] = static_cast<float>(s[i]);

  const double shaping = -100 * std::sqrt(s[0] * s[0] + s[1] * s[1]) -
                         100 * std::sqrt(s[2] * s[2] + s[3] * s[3]) - 100 * std::fabs(s[4]) +
                         10 * s[6] + 10 * s[7];
  double reward = 0.0;
  if (has_prev_shaping_) reward = shaping - prev_shaping_;
  prev_shaping_ = shaping;
  has_prev_shaping_ = true;
  reward -= m_power * 0.30;
  reward -= s_power * 0.03;

  *done = false;
  *end = END_UNSPECIFIED;
  if (p.game_over || std::fabs(s[0]) >= 1.0) {
    *done = true;
    *end = p.game_over ? END_CRASHED : END_OUT_OF_BOUNDS;
    reward = -100;
  }
  if (!lander->IsAwake()) {
    *done = true;
    *end = END_LANDED;
    reward = +100;
  }
  return reward;
}

StepResult LunarLander::Step(std::span<const float> action, std::span<float> obs) {
  COL_CHECK(action.size() == 2 && obs.size() == 8);
  COL_CHECK_MSG(!physics_->done, "LunarLander::Step after the episode ended; call Reset");
  bool done = false;
  StepResult r;
  const double reward = PhysicsStep(action[0], action[1], obs, &done, &r.end);
  ++steps_;
  episode_return_ += reward;
  r.terminated = done;
  if (!done && steps_ >= config_.max_episode_steps) {
    r.truncated = true;
    r.end = END_TIME_LIMIT;
  }
  physics_->done = r.terminated || r.truncated;
  if (config_.sparse) {
    r.reward = physics_->done ? static_cast<float>(episode_return_) : 0.0f;
  } else {
    r.reward = static_cast<float>(reward);
  }
  return r;
}

LunarLanderState LunarLander::state() const {
  const Physics& p = *physics_;
  LunarLanderState st;
  if (!p.lander) return st;
  st.lander_x = p.lander->GetPosition().x;
  st.lander_y = p.lander->GetPosition().y;
  st.lander_angle = p.lander->GetAngle();
  st.lander_vx = p.lander->GetLinearVelocity().x;
  st.lander_vy = p.lander->GetLinearVelocity().y;
  st.lander_w = p.lander->GetAngularVelocity();
  for (int i = 0; i < 2; ++i) {
    st.leg_x[i] = p.legs[i]->GetPosition().x;
    st.leg_y[i] = p.legs[i]->GetPosition().y;
    st.leg_angle[i] = p.legs[i]->GetAngle();
    st.leg_contact[i] = p.leg_contact[i];
  }
  st.awake = p.lander->IsAwake();
  st.game_over = p.game_over;
  st.shaping = prev_shaping_;
  st.steps = steps_;
  return st;
}

}  // namespace col::envsim
