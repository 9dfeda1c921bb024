// The col-actor process body: K environments acting with the newest weights
// from col/weights plus exploration noise, streaming TransitionChunks to
// col/transitions and an EpisodeSummary per episode to col/episodes; or, as an
// evaluator, the deterministic policy on fixed seeds every N learner steps. A
// training actor also has a pilot seat (col-pilot intervene): watched, it
// streams its env slot 0 on col/actor_live and steps in real time; flown, the
// pilot's steps go to the expert buffer on col/demonstrations.
// RunActor has one owner thread; `stop` may be set from a signal handler.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "actors/adder.h"
#include "actors/credit_gate.h"
#include "actors/intervention_adder.h"
#include "actors/noise_factory.h"
#include "actors/pilot_seat.h"
#include "actors/retained_chunks.h"
#include "envsim/environment.h"
#include "idl/base/status.h"
#include "idl/dds/participant.h"

namespace col::actors {

struct ActorServiceConfig {
  std::string env = "lunar-lander-continuous";  // registry name, gym id or external name
  // Makes each of the actor's environments (called on the actor's thread, before
  // it steps). Empty: envsim::MakeEnvironment(env). col.RemoteActor sets it to
  // wrap a Python object; the made environment's spec must be that of `env`.
  std::function<Result<std::unique_ptr<envsim::Environment>>()> make_env;
  uint32_t actor_id = 0;  // unique per actor process (tags chunks and episodes)
  uint64_t seed = 0;      // base of this actor's episode-seed and noise streams
  int num_envs = 1;       // environments stepped together
  NoiseConfig noise;      // exploration noise (evaluators use none)
  AdderConfig adder;      // chunk size and flush period

  bool evaluator = false;              // run evaluations instead of training episodes
  int eval_episodes = 10;              // episodes per evaluation
  uint64_t eval_seed = 1000000;        // first evaluation seed
  uint64_t eval_every_updates = 5000;  // learner steps between evaluations (0: only seconds)
  double eval_every_seconds = 0;       // also evaluate when this much time passed (0: off)

  // Pace stepping by col-replay's insert credit (col/insert_credit): pause, still
  // polling weights and control, while the rate limiter has no room, instead of
  // blocking in a chunk write. Off: always step (the replay's back-pressure applies).
  bool pace_by_credit = true;
  CreditGateConfig credit;  // staleness and resume threshold of the pacing
  // Chunks kept until a durable replay checkpoint holds them, and sent again to a
  // restarted replay or when lost on the way (needs pace_by_credit: the horizons
  // come with the credit). max_bytes 0: keep none.
  RetentionConfig retention;

  // Let pilots watch and fly this actor (training actors only; evaluators never).
  bool pilot_seat = true;
  PilotSeatConfig pilot;                  // pilot timeout, real-time pace
  InterventionAdderConfig interventions;  // segment size of the pilot's steps

  uint64_t max_env_steps = 0;     // stop after this many env steps (0: run until shutdown)
  double stats_seconds = 2.0;     // period of ActorStats on col/stats
  double wait_log_seconds = 5.0;  // period of "waiting for ..." messages
  dds::ParticipantConfig dds;     // profile, domain
};

// Runs until `stop`, a CONTROL_SHUTDOWN on col/control, or max_env_steps.
Status RunActor(const ActorServiceConfig& config, const std::atomic<bool>& stop);

}  // namespace col::actors
