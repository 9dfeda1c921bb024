#include "actors/pilot/intervene.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "idl/base/clock.h"
#include "idl/base/main_runner.h"
#include "idl/dds/endpoints.h"
#include "idl/dds/flags.h"
#include "idl/dds/topics.h"
#include "idl/proto/pilot.pb.h"
#include "idl/proto/stats.pb.h"

namespace col::pilot {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

std::string DefaultName() {
  char host[256] = {};
  if (::gethostname(host, sizeof(host) - 1) != 0) host[0] = '\0';
  return fmt::format("col-pilot/{}/{}", host[0] != '\0' ? host : "localhost", ::getpid());
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// "0, 1 (training); 1000 (evaluator)" from what col/stats showed.
std::string ListActors(const std::map<uint32_t, ActorStats>& actors) {
  std::vector<std::string> flyable, other;
  for (const auto& [id, a] : actors) {
    if (a.pilotable()) {
      flyable.push_back(a.pilot_holder().empty()
                            ? std::to_string(id)
                            : fmt::format("{} (held by {})", id, a.pilot_holder()));
    } else {
      other.push_back(fmt::format("{} ({})", id, a.evaluator() ? "evaluator" : "no pilot seat"));
    }
  }
  std::string s =
      flyable.empty() ? "none to fly" : "to fly: " + fmt::format("{}", fmt::join(flyable, ", "));
  if (!other.empty()) s += fmt::format("; not flyable: {}", fmt::join(other, ", "));
  return s;
}

class Pilot {
 public:
  Pilot(const InterveneConfig& c, const std::atomic<bool>& stop, const InterveneHook& hook)
      : c_(c),
        stop_(stop),
        hook_(hook),
        name_(c.name.empty() ? DefaultName() : c.name),
        target_(fmt::format("col-actor/{}", c.actor_id)) {}
  Status Run();

 private:
  Status Open();
  // Waits for the actor in col/stats; the errors of RunIntervene.
  Status FindActor();
  Status Send(PilotCommandKind kind, std::span<const float> action = {}, uint32_t max_steps = 0);
  // Takes the actor's live messages: answers for this pilot, the newest step.
  Status TakeLive(milliseconds wait);
  Status Fly();
  // Gives control back if held, stops watching.
  void Leave();

  const InterveneConfig& c_;
  const std::atomic<bool>& stop_;
  const InterveneHook& hook_;
  const std::string name_;
  const std::string target_;
  std::unique_ptr<dds::Participant> participant_;
  std::optional<dds::Reader<Stats>> stats_;
  std::optional<dds::Reader<ActorLive>> live_;
  std::optional<dds::Writer<PilotCommand>> commands_;
  std::unique_ptr<PilotWindow> window_;  // --input keyboard|gamepad, until input_ takes it
  std::unique_ptr<PilotInput> input_;
  uint64_t sequence_ = 0;
  Clock::time_point last_sent_ = Clock::now() - std::chrono::hours(1);
  Clock::time_point last_live_ = Clock::now();  // the actor's last message
  Clock::time_point asked_at_;                  // the take-over sent (view_.asking)

  std::optional<ActorLive> newest_;  // with a step
  uint64_t newest_serial_ = 0;       // live steps taken so far (identifies newest_)
  bool watching_ = false;            // the actor confirmed the watch
  bool holding_ = false;             // the actor confirmed this pilot's hold
  bool released_ = false;
  Status refused_;  // a refused take-over
  PilotView view_;
  uint64_t pilot_steps_ = 0, policy_steps_after_ = 0, late_actions_ = 0;
  uint64_t last_latency_sequence_ = 0;
  std::vector<double> latencies_ms_;
};

Status Pilot::Open() {
  dds::ParticipantConfig pc = c_.dds;
  pc.name = "col-pilot";
  COL_ASSIGN_OR_RETURN(participant_, dds::Participant::Create(pc));
  COL_RETURN_IF_ERROR(dds::Open(*participant_, dds::kStats, &stats_));
  COL_RETURN_IF_ERROR(dds::Open(*participant_, dds::kActorLive, &live_));
  COL_RETURN_IF_ERROR(dds::Open(*participant_, dds::kPilotCommands, &commands_));
  return Status::Ok();
}

Status Pilot::FindActor() {
  std::map<uint32_t, ActorStats> actors;
  const auto start = Clock::now();
  const auto deadline = start + std::chrono::duration_cast<Clock::duration>(
                                    std::chrono::duration<double>(c_.wait_seconds));
  // A stepping actor reports every 2 s (training actors only once they have
  // weights; evaluators while they wait too): once the target is seen, or 3 s
  // after the first flyable actor showed up, the list is complete enough to
  // judge the id.
  std::optional<Clock::time_point> first_seen;
  while (!stop_.load()) {
    COL_ASSIGN_OR_RETURN(auto stats, stats_->WaitTake(milliseconds(100)));
    for (const Stats& s : stats) {
      if (!s.has_actor()) continue;
      if (!first_seen && s.actor().pilotable()) first_seen = Clock::now();
      actors[s.actor().actor_id()] = s.actor();
    }
    const auto now = Clock::now();
    if (actors.count(c_.actor_id) || (first_seen && now - *first_seen > std::chrono::seconds(3)) ||
        now >= deadline) {
      break;
    }
  }
  if (stop_.load()) return Cancelled("stopped while looking for actors");
  const int domain = participant_->domain_id();
  if (actors.empty()) {
    return Unavailable(fmt::format(
        "no col-actor on DDS domain {} within {:.0f} s (is a col-launch run on this domain? "
        "give its --dds-domain)",
        domain, c_.wait_seconds));
  }
  spdlog::info("actors on DDS domain {}: {}", domain, ListActors(actors));
  auto it = actors.find(c_.actor_id);
  if (it == actors.end()) {
    return InvalidArgument(fmt::format("no actor {} on DDS domain {}; actors there: {}",
                                       c_.actor_id, domain, ListActors(actors)));
  }
  if (!it->second.pilotable()) {
    return InvalidArgument(fmt::format("{} cannot be flown ({}); actors there: {}", target_,
                                       it->second.evaluator() ? "an evaluator" : "no pilot seat",
                                       ListActors(actors)));
  }
  return Status::Ok();
}

Status Pilot::Send(PilotCommandKind kind, std::span<const float> action, uint32_t max_steps) {
  PilotCommand m;
  m.set_pilot(name_);
  m.set_target(target_);
  m.set_kind(kind);
  m.set_sequence(++sequence_);
  m.mutable_action()->Add(action.begin(), action.end());
  m.set_max_steps(max_steps);
  m.set_send_time_ns(UnixNanos());
  last_sent_ = Clock::now();
  return commands_->Write(m);
}

Status Pilot::TakeLive(milliseconds wait) {
  COL_ASSIGN_OR_RETURN(auto messages, live_->WaitTake(wait));
  for (ActorLive& m : messages) {
    if (m.actor_id() != c_.actor_id) continue;
    for (const PilotReply& r : m.replies()) {
      if (r.pilot() != name_) continue;
      if (!r.accepted()) {
        spdlog::warn("{} refused: {}", target_, r.message());
        if (r.kind() == PILOT_TAKE_CONTROL) {
          refused_ = FailedPrecondition(r.message());
          view_.refusal = r.message();
          view_.asking = false;
        }
        continue;
      }
      if (r.kind() != PILOT_WATCH || !watching_) spdlog::info("{}", r.message());
      if (r.kind() == PILOT_WATCH) watching_ = true;
      if (r.kind() == PILOT_TAKE_CONTROL) {
        holding_ = true;
        view_.asking = false;
        view_.refusal.clear();
        view_.hold_steps = 0;
      }
      if (r.kind() == PILOT_RELEASE && holding_) {
        holding_ = false;
        released_ = true;
        view_.steps_since_release = 0;
      }
    }
    if (std::find(m.watchers().begin(), m.watchers().end(), name_) != m.watchers().end()) {
      watching_ = true;
    }
    last_live_ = Clock::now();
    if (holding_ && m.holder() != name_) {
      // The actor took control back without news this pilot saw (it stopped
      // watching this pilot after a stall, say): the stream's holder is the truth.
      spdlog::warn("{} is no longer held by this pilot (it says: {})", target_,
                   m.holder().empty() ? "driven by its policy" : "held by " + m.holder());
      holding_ = false;
      released_ = true;
      view_.steps_since_release = 0;
    }
    if (!m.has_step()) continue;
    const LiveStep& s = m.step();
    ++view_.watched_steps;
    if (s.controller() == CONTROLLER_PILOT && s.pilot() == name_) {
      ++pilot_steps_;
      view_.hold_steps = s.hold_steps();
      if (s.action_sequence() != last_latency_sequence_) {
        last_latency_sequence_ = s.action_sequence();
        if (s.applied_time_ns() >= s.action_send_time_ns()) {
          latencies_ms_.push_back(
              static_cast<double>(s.applied_time_ns() - s.action_send_time_ns()) * 1e-6);
        }
      } else {
        ++late_actions_;  // the actor stepped on with the previous action
      }
    } else if (released_) {
      ++view_.steps_since_release;
      if (s.controller() == CONTROLLER_POLICY) ++policy_steps_after_;
    }
    if (input_) input_->Observe(m);
    newest_ = std::move(m);
    ++newest_serial_;
  }
  return Status::Ok();
}

Status Pilot::Fly() {
  // Watch until the actor streams (re-sending the watch: commands are volatile,
  // and the actor's reader may match after the first).
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(c_.wait_seconds));
  while (!newest_ && !stop_.load()) {
    if (Clock::now() >= deadline) {
      return Unavailable(fmt::format(
          "{} does not stream its state within {:.0f} s (still waiting for weights from "
          "col-learner, or paused?)",
          target_, c_.wait_seconds));
    }
    if (Clock::now() - last_sent_ >= milliseconds(c_.heartbeat_ms)) {
      COL_RETURN_IF_ERROR(Send(PILOT_WATCH));
    }
    COL_RETURN_IF_ERROR(TakeLive(milliseconds(20)));
  }
  if (stop_.load()) return Cancelled("stopped before the actor streamed");
  // The env comes with the live state (col/stats does not carry it).
  if (c_.input == "scripted") {
    COL_ASSIGN_OR_RETURN(input_,
                         FlagValueError(ScriptedInput::Create(newest_->env().name(), c_.scripted)));
  } else {
    COL_ASSIGN_OR_RETURN(
        input_, WindowInput::Create(newest_->env(), target_,
                                    {.device = c_.input, .screenshot_dir = c_.screenshot_dir},
                                    std::move(window_)));
  }
  input_->Observe(*newest_);
  const double pace = newest_->steps_per_second() > 0 ? newest_->steps_per_second() : 50.0;
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / pace));
  spdlog::info("watching {} ({}), {:.0f} steps/s", target_, newest_->env().name(), pace);
  std::vector<float> action(newest_->env().action_dim());
  uint64_t acted_on = 0;  // newest_serial_ of the state the last action answered
  bool asked = false;     // a non-interactive input asks once
  auto next_frame = Clock::now();
  while (!stop_.load()) {
    const auto now = Clock::now();
    if (now < next_frame) {
      COL_RETURN_IF_ERROR(TakeLive(std::chrono::ceil<milliseconds>(next_frame - now)));
      continue;
    }
    COL_RETURN_IF_ERROR(TakeLive(milliseconds(0)));
    if (holding_ && newest_serial_ == acted_on && now < next_frame + period / 2) {
      // The step answering the last action has not been shown yet: wait for it
      // (a little) rather than let the frame pass without an action.
      COL_RETURN_IF_ERROR(TakeLive(milliseconds(1)));
      continue;
    }
    next_frame = std::max(next_frame + period, now);
    if (!refused_.ok() && !input_->interactive()) return refused_;
    if (view_.asking && now - asked_at_ > std::chrono::seconds(2)) {
      spdlog::warn("{} did not answer the take-over within 2 s; ask again", target_);
      view_.asking = false;
    }
    refused_ = Status::Ok();
    view_.live = &*newest_;
    view_.holding = holding_;
    view_.released = released_;
    if (hook_) hook_(view_);
    const PilotIntent intent = input_->Frame(view_, action);
    if (intent.quit) break;
    if (intent.take_control && !holding_ && !view_.asking && !(asked && !input_->interactive())) {
      COL_RETURN_IF_ERROR(Send(PILOT_TAKE_CONTROL, action, intent.max_steps));
      acted_on = newest_serial_;
      asked = true;
      view_.asking = true;
      asked_at_ = Clock::now();
      continue;
    }
    if (holding_ && intent.give_back) {
      COL_RETURN_IF_ERROR(Send(PILOT_RELEASE));
      continue;
    }
    // One action per state: the step it answers has to be seen before the next.
    if (holding_ && newest_serial_ != acted_on) {
      COL_RETURN_IF_ERROR(Send(PILOT_ACTION, action));
      acted_on = newest_serial_;
      continue;
    }
    if (Clock::now() - last_sent_ >= milliseconds(c_.heartbeat_ms)) {
      // A watched actor streams every step: silent for a second, it may have
      // stopped watching this pilot (a stall past its timeout); asking again is
      // harmless (the watch is idempotent) and brings the stream back.
      const bool streaming = Clock::now() - last_live_ < std::chrono::seconds(1);
      COL_RETURN_IF_ERROR(Send(watching_ && streaming ? PILOT_HEARTBEAT : PILOT_WATCH));
    }
  }
  return stop_.load() ? Cancelled("stopped by a signal") : Status::Ok();
}

void Pilot::Leave() {
  if (!commands_) return;
  if (holding_) (void)Send(PILOT_RELEASE);
  (void)Send(PILOT_UNWATCH);
  (void)commands_->WaitForAcknowledgments(std::chrono::seconds(1));
}

Status Pilot::Run() {
  if (c_.input != "scripted") {
    // Before the actor is looked for: no display is said at once, and opening
    // the window (SDL's start-up can take a while) cannot make the watch lapse.
    COL_ASSIGN_OR_RETURN(window_, WindowInput::OpenWindow(target_));
  }
  COL_RETURN_IF_ERROR(Open());
  COL_RETURN_IF_ERROR(FindActor());
  Status s = Fly();
  Leave();
  spdlog::info("{}: drove {} steps as {} ({} with a late action), then watched {} policy steps",
               target_, pilot_steps_, input_ ? input_->device() : c_.input, late_actions_,
               policy_steps_after_);
  if (!latencies_ms_.empty()) {
    spdlog::info(
        "send-to-apply latency over {} actions: p50 {:.3f} ms, p90 {:.3f} ms, p99 {:.3f} ms, max "
        "{:.3f} ms",
        latencies_ms_.size(), Percentile(latencies_ms_, 0.5), Percentile(latencies_ms_, 0.9),
        Percentile(latencies_ms_, 0.99),
        *std::max_element(latencies_ms_.begin(), latencies_ms_.end()));
  }
  return s;
}

}  // namespace

CLI::App* AddInterveneCommand(CLI::App& app, InterveneConfig* c) {
  CLI::App* sub = app.add_subcommand(
      "intervene", "Join a running col-launch run, watch an actor, take control and give it back");
  sub->add_option("--actor", c->actor_id, "Actor to watch and fly (its --actor-id)")->required();
  sub->add_option("--input", c->input,
                  "Where actions come from: scripted (the expert), keyboard or gamepad (a window)")
      ->check(CLI::IsMember({"scripted", "keyboard", "gamepad"}))
      ->capture_default_str();
  sub->add_option("--screenshot-dir", c->screenshot_dir,
                  "--input keyboard|gamepad: where F12 writes col-pilot-<n>.png")
      ->capture_default_str();
  sub->add_option("--expert", c->scripted.expert, "--input scripted: the expert flying")
      ->capture_default_str();
  sub->add_option("--take-after-steps", c->scripted.take_after_steps,
                  "--input scripted: watched steps before taking control")
      ->capture_default_str();
  sub->add_option("--hold-steps", c->scripted.hold_steps,
                  "--input scripted: steps to fly before giving control back (0: until stopped)")
      ->capture_default_str();
  sub->add_option("--watch-after-steps", c->scripted.watch_after_steps,
                  "--input scripted: steps to watch after giving control back, then leave")
      ->capture_default_str();
  sub->add_option("--wait-seconds", c->wait_seconds,
                  "Longest wait for the actor to show up and stream")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--heartbeat-ms", c->heartbeat_ms, "Heartbeat period")
      ->check(CLI::Range(10, 400))
      ->capture_default_str();
  sub->add_option("--name", c->name, "Pilot name (default col-pilot/<host>/<pid>)");
  dds::AddDdsFlags(*sub, &c->dds);
  return sub;
}

Status RunIntervene(const InterveneConfig& config, const std::atomic<bool>& stop,
                    const InterveneHook& hook) {
  Pilot p(config, stop, hook);
  return p.Run();
}

}  // namespace col::pilot
