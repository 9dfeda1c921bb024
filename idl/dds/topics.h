// Every DDS topic of col in one place: its name, message type and QoS. Processes
// name topics only through these constants (col::dds::kTransitions, ...), never
// by their own strings. Plain constexpr data: safe to use from any thread.
//
// The QoS here is what the topic means (reliability, durability, history,
// limits); transport and timing knobs live in the XML profiles
// (deploy/fastdds/local.xml). docs/transport.md has the table with reasons.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

namespace col {
class TransitionChunk;
class EpisodeSummary;
class WeightSnapshot;
class SampleRequest;
class SampleBatch;
class PriorityUpdate;
class Demonstration;
class Stats;
class Control;
class InsertCredit;
class PilotCommand;
class ActorLive;
}  // namespace col

namespace col::dds {

enum class Reliability : uint8_t { kBestEffort, kReliable };
enum class Durability : uint8_t { kVolatile, kTransientLocal };
enum class HistoryKind : uint8_t { kKeepLast, kKeepAll };

// The QoS of one topic, applied to both its writers and its readers.
struct TopicQos {
  // Reliable: lost packets are repaired, a full history blocks the writer.
  Reliability reliability = Reliability::kReliable;
  // TransientLocal: a writer keeps its last `depth` samples for late-joining readers.
  Durability durability = Durability::kVolatile;
  // KeepAll: nothing is overwritten, back-pressure instead. KeepLast: newest `depth` win.
  HistoryKind history = HistoryKind::kKeepLast;
  // KeepLast depth (samples kept per history). Ignored for KeepAll.
  int32_t depth = 1;
  // Resource limit of each writer's and reader's history, in samples: for KeepAll
  // the number of unacknowledged (writer) or untaken (reader) samples before
  // back-pressure. Must be >= depth.
  int32_t max_samples = 64;
  // Readers reject larger bodies (counted as "oversized"); writers refuse them.
  uint32_t max_payload_bytes = 1u << 20;
  // Payload size preallocated per history slot; larger samples reallocate.
  uint32_t initial_payload_bytes = 1024;
  // How long a reliable writer's Write may block on a full history (ms).
  uint32_t max_blocking_ms = 1000;
};

// A topic's name, its message type and QoS, and who talks on it (for the docs
// table and diagnostics).
struct TopicSpec {
  std::string_view name;          // DDS topic name, e.g. "col/transitions"
  std::string_view message_type;  // protobuf full name, e.g. "col.TransitionChunk"
  TopicQos qos;
  std::string_view producers;  // processes that write it
  std::string_view consumers;  // processes that read it
};

// A TopicSpec tagged with its message type, so Writer<T>/Reader<T> can only be
// opened on a topic of type T.
template <typename T>
struct Topic {
  TopicSpec spec;
};

// Actor -> replay: 64-step chunks of experience. Reliable and KeepAll so no
// transition is lost; the history bound gives back-pressure to fast actors.
inline constexpr Topic<TransitionChunk> kTransitions{{
    .name = "col/transitions",
    .message_type = "col.TransitionChunk",
    .qos = {.reliability = Reliability::kReliable,
            .durability = Durability::kVolatile,
            .history = HistoryKind::kKeepAll,
            .depth = 1,
            .max_samples = 256,
            .max_payload_bytes = 4u << 20,
            .initial_payload_bytes = 6 * 1024,
            .max_blocking_ms = 1000},
    .producers = "col-actor",
    .consumers = "col-replay",
}};

// Actor -> learner/launcher: one summary per finished episode.
inline constexpr Topic<EpisodeSummary> kEpisodes{{
    .name = "col/episodes",
    .message_type = "col.EpisodeSummary",
    .qos = {.reliability = Reliability::kReliable,
            .durability = Durability::kVolatile,
            .history = HistoryKind::kKeepLast,
            .depth = 256,
            .max_samples = 256,
            .max_payload_bytes = 64u << 10,
            .initial_payload_bytes = 256,
            .max_blocking_ms = 100},
    .producers = "col-actor",
    .consumers = "col-learner, col-launch",
}};

// Learner -> actors: the newest policy weights. TransientLocal KeepLast 1, so a
// late-joining actor gets the current weights on match and never a stale backlog.
inline constexpr Topic<WeightSnapshot> kWeights{{
    .name = "col/weights",
    .message_type = "col.WeightSnapshot",
    .qos = {.reliability = Reliability::kReliable,
            .durability = Durability::kTransientLocal,
            .history = HistoryKind::kKeepLast,
            .depth = 1,
            .max_samples = 1,
            .max_payload_bytes = 64u << 20,
            .initial_payload_bytes = 256 * 1024,
            .max_blocking_ms = 1000},
    .producers = "col-learner",
    .consumers = "col-actor",
}};

// Learner -> replay: requests for batches (request/response wants KeepLast).
inline constexpr Topic<SampleRequest> kSampleRequests{{
    .name = "col/sample_requests",
    .message_type = "col.SampleRequest",
    .qos = {.reliability = Reliability::kReliable,
            .durability = Durability::kVolatile,
            .history = HistoryKind::kKeepLast,
            .depth = 64,
            .max_samples = 64,
            .max_payload_bytes = 4u << 10,
            .initial_payload_bytes = 64,
            .max_blocking_ms = 100},
    .producers = "col-learner",
    .consumers = "col-replay",
}};

// Replay -> learner: one batch per request.
inline constexpr Topic<SampleBatch> kSampleBatches{{
    .name = "col/sample_batches",
    .message_type = "col.SampleBatch",
    .qos = {.reliability = Reliability::kReliable,
            .durability = Durability::kVolatile,
            .history = HistoryKind::kKeepLast,
            .depth = 16,
            .max_samples = 16,
            .max_payload_bytes = 16u << 20,
            .initial_payload_bytes = 64 * 1024,
            .max_blocking_ms = 1000},
    .producers = "col-replay",
    .consumers = "col-learner",
}};

// Learner -> replay: new priorities for sampled items (prioritized replay).
inline constexpr Topic<PriorityUpdate> kPriorities{{
    .name = "col/priorities",
    .message_type = "col.PriorityUpdate",
    .qos = {.reliability = Reliability::kReliable,
            .durability = Durability::kVolatile,
            .history = HistoryKind::kKeepAll,
            .depth = 1,
            .max_samples = 64,
            .max_payload_bytes = 4u << 20,
            .initial_payload_bytes = 4 * 1024,
            .max_blocking_ms = 1000},
    .producers = "col-learner",
    .consumers = "col-replay",
}};

// Demonstrator/intervention tools -> replay: expert episodes added at run time.
inline constexpr Topic<Demonstration> kDemonstrations{{
    .name = "col/demonstrations",
    .message_type = "col.Demonstration",
    .qos = {.reliability = Reliability::kReliable,
            .durability = Durability::kVolatile,
            .history = HistoryKind::kKeepAll,
            .depth = 1,
            .max_samples = 64,
            .max_payload_bytes = 16u << 20,
            .initial_payload_bytes = 16 * 1024,
            .max_blocking_ms = 1000},
    .producers = "col-demo, human interface",
    .consumers = "col-replay",
}};

// Every service -> monitors: periodic counters. Best effort: the next report
// replaces a lost one.
inline constexpr Topic<Stats> kStats{{
    .name = "col/stats",
    .message_type = "col.Stats",
    .qos = {.reliability = Reliability::kBestEffort,
            .durability = Durability::kVolatile,
            .history = HistoryKind::kKeepLast,
            .depth = 32,
            .max_samples = 32,
            .max_payload_bytes = 64u << 10,
            .initial_payload_bytes = 512,
            .max_blocking_ms = 100},
    .producers = "col-replay, col-learner, col-actor",
    .consumers = "col-launch, monitors",
}};

// Commands to every process: phase changes, pause/resume, shutdown. In col 0.1
// only col-learner writes (CONTROL_SHUTDOWN when its env-step budget is
// reached); the rest is reserved for a launcher or operator (control.proto).
// TransientLocal so a process that starts late sees the commands in force.
inline constexpr Topic<Control> kControl{{
    .name = "col/control",
    .message_type = "col.Control",
    .qos = {.reliability = Reliability::kReliable,
            .durability = Durability::kTransientLocal,
            .history = HistoryKind::kKeepLast,
            .depth = 8,
            .max_samples = 8,
            .max_payload_bytes = 4u << 10,
            .initial_payload_bytes = 128,
            .max_blocking_ms = 100},
    .producers = "col-learner, operator",
    .consumers = "every process",
}};

// Replay -> actors: how many more transitions the rate limiter admits, and each
// actor's share (pacing by credit). KeepLast 1: only the newest credit matters,
// and a newer message replaces one a slow actor has not read. Volatile: the
// replay republishes at least every 250 ms, so a late joiner is current at once.
// Best effort: a reliable KeepLast-1 reader delivers nothing while a newer sample
// waits behind a lost one, and at up to 200 messages/s a lossy link with a
// 100 ms round trip always has one lost (netns_faults: no credit for 35 s at 10 %
// loss, 50 ms each way); a lost credit is replaced by the next.
inline constexpr Topic<InsertCredit> kInsertCredit{{
    .name = "col/insert_credit",
    .message_type = "col.InsertCredit",
    .qos = {.reliability = Reliability::kBestEffort,
            .durability = Durability::kVolatile,
            .history = HistoryKind::kKeepLast,
            .depth = 1,
            .max_samples = 1,
            .max_payload_bytes = 64u << 10,
            .initial_payload_bytes = 256,
            .max_blocking_ms = 100},
    .producers = "col-replay",
    .consumers = "col-actor",
}};

// Pilots -> actors: watch, take control, give back, the pilot's actions,
// heartbeats (col-pilot intervene). Reliable, so a take-over or a release is
// never lost; KeepLast 64 bounds what an actor that does not read holds (an
// action is superseded by the next anyway); a short blocking time so a pilot's
// input loop never stalls behind a slow actor.
inline constexpr Topic<PilotCommand> kPilotCommands{{
    .name = "col/pilot_commands",
    .message_type = "col.PilotCommand",
    .qos = {.reliability = Reliability::kReliable,
            .durability = Durability::kVolatile,
            .history = HistoryKind::kKeepLast,
            .depth = 64,
            .max_samples = 64,
            .max_payload_bytes = 4u << 10,
            .initial_payload_bytes = 128,
            .max_blocking_ms = 20},
    .producers = "col-pilot",
    .consumers = "col-actor",
}};

// Watched actor -> pilots: a message per step of its env slot 0 while watched,
// and its answers to commands. Reliable KeepLast 16: a refusal is not lost, yet
// a pilot that falls behind loses old frames rather than stalling the actor.
// Volatile: a state is only news for the moment it is sent.
inline constexpr Topic<ActorLive> kActorLive{{
    .name = "col/actor_live",
    .message_type = "col.ActorLive",
    .qos = {.reliability = Reliability::kReliable,
            .durability = Durability::kVolatile,
            .history = HistoryKind::kKeepLast,
            .depth = 16,
            .max_samples = 16,
            .max_payload_bytes = 64u << 10,
            .initial_payload_bytes = 512,
            .max_blocking_ms = 5},
    .producers = "col-actor",
    .consumers = "col-pilot",
}};

// All of the above, for tools that list or check topics.
std::span<const TopicSpec> AllTopics();

}  // namespace col::dds
