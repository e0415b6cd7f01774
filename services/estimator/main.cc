// swarmtrack-estimator --vehicle N --scenario FILE: one vehicle's consensus estimator.
// Per step k: own ObservationPacket(k); the others' VehicleStatePacket(k) through the radio ->
// NeighbourTable; BeginStep; rounds_per_step() rounds of ConsensusPacket exchange (each round:
// publish, wait until the packets of every expected neighbour arrived or the lease, Advance);
// publishes TargetEstimatePacket(k). The algorithm is estimation::VehicleEstimator, unchanged; what
// each wait waits for, when it gives up, who is alive and which packets a round uses is
// estimation::ConsensusRounds (unit tested with a fake clock): this file only feeds it.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <fstream>
#include <iostream>
#include <set>
#include <tuple>

#include "swarmtrack/core/clock.h"
#include "swarmtrack/estimation/consensus_rounds.h"
#include "swarmtrack/estimation/vehicle_estimator.h"
#include "swarmtrack/protocol/neighbour_table.h"
#include "swarmtrack/service/heartbeat.h"
#include "swarmtrack/service/service.h"
#include "swarmtrack/sim/simulation.h"

using namespace swarmtrack;            // NOLINT
using namespace swarmtrack::service;   // NOLINT
using protocol::ConsensusPacket;
using protocol::ObservationPacket;
using protocol::TargetEstimatePacket;
using protocol::VehicleStatePacket;

namespace {

/// The id of the world's (single) target: GroundTruth targets[0].id, TargetEstimate.target.
constexpr std::uint32_t kWorldTarget = 0;

/// Round latencies of a whole run in bounded memory: every round counted, at most kCap samples kept
/// (uniform reservoir, fixed seed: the same rounds for the same count). Unbounded, the samples were
/// the estimator's growth with the run (~48 B per step at 3 rounds, twice that in vector capacity:
/// ~14 MB an hour at 20 Hz).
class LatencySamples {
 public:
  static constexpr std::size_t kCap = 16384;
  void Add(double us) {
    ++count_;
    if (samples_.size() < kCap) {
      samples_.push_back(us);
      return;
    }
    state_ += 0x9E3779B97F4A7C15ULL;  // SplitMix64
    std::uint64_t z = state_;
    z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
    z ^= z >> 31U;
    const std::uint64_t slot = z % count_;
    if (slot < kCap) samples_[slot] = us;
  }
  nlohmann::json Json() const {
    if (samples_.empty()) return {{"count", 0}};
    std::vector<double> us = samples_;
    std::sort(us.begin(), us.end());
    return {{"count", count_},
            {"median", us[us.size() / 2]},
            {"p99", us[std::min(us.size() - 1, us.size() * 99 / 100)]},
            {"samples", us}};
  }

 private:
  std::vector<double> samples_;
  std::uint64_t count_ = 0;
  std::uint64_t state_ = 0;
};

class EstimatorService {
 public:
  EstimatorService(const ServiceArgs& args, const scenario::Scenario& sc, transport::Transport& t)
      : args_(args),
        sc_(sc),
        id_(static_cast<VehicleId>(args.vehicle)),
        n_(static_cast<std::size_t>(sc.vehicles)),
        estimator_(id_, sc.estimator),
        rounds_({.self = id_,
                 .vehicles = n_,
                 .rounds_per_step = estimator_.rounds_per_step(),
                 .step_budget =
                     core::Seconds(radio::HopSchedule::kBudgetFraction * (args.realtime ? sc.dt_s : args.lease_s))}),
        // --radio-range network: the network applies C_r; the neighbours are those heard this step
        // (the lockstep step waits for every reachable one), not those heard within the timeout: a
        // stale entry of a vehicle now out of range would count in the consensus degree.
        table_(id_, args.radio_in_network ? kNoRange : sc.radio.range_m,
               args.radio_in_network
                   ? 0U
                   : static_cast<std::uint64_t>(std::llround(sc.radio.neighbour_timeout_s / sc.dt_s))),
        range_(std::make_shared<transport::RadioRange>(sc.radio.range_m)),
        run_clock_(t.run_clock()),
        lockstep_(t, {id_, transport::ProcessKind::kEstimator}),
        heartbeat_(t, {id_, transport::ProcessKind::kEstimator}) {
    if (args.radio_in_network) network_range_.emplace(t, id_, sc.radio.range_m);
    const auto placement = sim::InitialPlacement(sc, sim::RunSeed(sc.seed, 0));
    if (placement[id_].has_centre) estimator_.SetInitialCentre(placement[id_].centre);
    Endpoints endpoints(t);
    obs_ = endpoints.Reader<ObservationPacket>(
        {.topic = VehicleTopic(transport::MessageTraits<ObservationPacket>::kTopic, id_), .qos = StepDataReaderQos()});
    states_ = endpoints.Reader<VehicleStatePacket>({.topic = std::nullopt, .qos = StepDataReaderQos()});
    // Own packets are dropped in the transport (same participant), before counting.
    consensus_ = endpoints.Reader<ConsensusPacket>(
        {.topic = std::nullopt, .qos = StepDataReaderQos(), .ignore_own_participant = true});
    out_ = endpoints.Writer<ConsensusPacket>();
    est_ = endpoints.Writer<TargetEstimatePacket>(
        {.topic = VehicleTopic(transport::MessageTraits<TargetEstimatePacket>::kTopic, id_), .qos = std::nullopt});
    // The same estimate on the shared topic, for vehicles of other kinds (chameleons) that track
    // this target too; DDS sends nothing while no reader matched.
    shared_ = endpoints.Writer<TargetEstimatePacket>({.topic = std::nullopt, .qos = SharedEstimateQos()});
    error_ = SetupError(endpoints, lockstep_, network_range_);
    if (!error_.empty()) return;
    heartbeat_.Count(*obs_);
    heartbeat_.Count(*states_);
    heartbeat_.Count(*consensus_);
    heartbeat_.Count(*out_);
    heartbeat_.Count(*est_);
    heartbeat_.Count(*shared_);
    lockstep_.SetHeartbeat(&heartbeat_);
    if (!heartbeat_.ok())
      std::cerr << "swarmtrack-estimator: vehicle " << id_ << ": no heartbeats: " << heartbeat_.error() << "\n";
    heartbeat_.Start();
    obs_admission_.Install(*obs_);
    state_admission_.Install(*states_);
    // Range filter on states done here (not SetRadioRange) so that an out-of-range state still
    // tells us the sender is alive; the transport counts the false as dropped_range.
    states_->SetFilter([this](const VehicleStatePacket& p) {
      if (p.header.sender == id_) return false;
      const bool in_range = network_range_ || range_->InRange(p.position);
      rounds_.StateArrived(p.header.sender, p.step, in_range);
      return in_range;
    });
    consensus_->SetValidator([this](const ConsensusPacket& p, std::string* why) { return rounds_.Validate(p, why); });
    // Lockstep with a radio delay (transport::Reader::SetLateHook): a packet the delay makes due after
    // its own step cannot be used there; it is counted as arrived so that nothing waits for it (as
    // sim::Radio: a round proceeds without a packet that is not there), and it comes out later.
    states_->SetLateHook([this](const VehicleStatePacket& p) {
      if (p.header.sender != id_)
        rounds_.StateArrived(p.header.sender, p.step, network_range_ || range_->InRange(p.position));
    });
    consensus_->SetLateHook([this](const ConsensusPacket& p) {
      std::string why;
      if (rounds_.Validate(p, &why) && (network_range_ || range_->InRange(p.sender_position)))
        rounds_.ConsensusArrived(p);
    });
    if (hops_) {  // each hop of a step at its own run time, as sim::Simulation (radio::HopSchedule)
      states_->SetHopSchedule([s = *hops_](const VehicleStatePacket& p) { return sim::StateHop(s, p); });
      consensus_->SetHopSchedule(
          [s = *hops_, e = sc.estimator](const ConsensusPacket& p) { return sim::ConsensusHop(s, e, p); });
    }
    // Stateful checks only for what passed the stateless ones: the writer that speaks for the
    // sender, then one packet per key (the same again is a duplicate, a different one from that
    // writer a conflict: neither copy is used).
    consensus_->SetWriterCheck([this](const ConsensusPacket& p, std::uint64_t writer, std::string* why) {
      switch (rounds_.CheckWriter(p, writer)) {
        case estimation::ConsensusRounds::WriterVerdict::kNew:
          return true;
        case estimation::ConsensusRounds::WriterVerdict::kForeign:
          return (*why = "not from the writer that speaks for this sender", false);
        case estimation::ConsensusRounds::WriterVerdict::kDuplicate:
          return (*why = "duplicate round", false);
        case estimation::ConsensusRounds::WriterVerdict::kConflict:
          break;
      }
      std::cerr << "swarmtrack-estimator: vehicle " << id_ << ": two different packets from vehicle " << p.header.sender
                << " for step " << p.step << " exchange " << static_cast<int>(p.exchange) << " round "
                << static_cast<int>(p.round) << ": neither is used\n";
      return (*why = "conflicting packet for this round", false);
    });
    if (!network_range_) consensus_->SetRadioRange(range_);
    consensus_->SetFilter([this](const ConsensusPacket& p) {  // in range: arrived (loss may still drop it)
      rounds_.ConsensusArrived(p);
      return true;
    });
    const double loss = args.loss >= 0.0 ? args.loss : sc.radio.loss;
    if (loss > 0.0 || sc.radio.loss_per_m > 0.0) {  // the per-metre term rides on the loss model
      consensus_->SetLoss(ConsensusLoss(sc, id_, loss));
      states_->SetLoss(StateLoss(sc, id_, loss));
    }
  }
  const std::string& error() const { return error_; }

  int Run() {
    const auto deadline = service::Now() + core::Seconds(args_.discovery_timeout_s);
    std::vector<MatchCheck> extra;
    if (network_range_) extra.push_back(network_range_->Check());
    // Chameleons reading the shared topic (plus the recorder, which reads it too), when asked for:
    // by default a swarm runs alone.
    if (args_.estimate_readers > 0) {
      extra.push_back(Readers("shared target_estimate", *shared_, args_.ExpectedReaders(args_.estimate_readers)));
    }
    if (!WaitMatched("swarmtrack-estimator",
                     Concat(Concat(lockstep_.Checks(), std::move(extra)), {Writers("observation", *obs_, 1), Writers("vehicle_state", *states_, n_),
                      Readers("consensus", *out_, args_.ExpectedReaders(n_)), Writers("consensus", *consensus_, n_),
                      Readers("target_estimate", *est_, args_.ExpectedReaders(3))}),
                     deadline)) {
      return StopRequested() ? 0 : 1;
    }
    if (!args_.run_dir.empty()) dump_.open(args_.run_dir + "/estimates-v" + std::to_string(id_) + ".csv");
    heartbeat_.SetState(transport::ProcessState::kRunning);
    lockstep_.Run([this](const transport::ClockTickPacket& tick) { StepOnce(tick); });
    heartbeat_.Stop();
    const nlohmann::json drained = DrainStates();
    nlohmann::json j;
    j["vehicle"] = id_;
    j["vehicle_state_drained_at_exit"] = drained;
    j["consensus"] = CountersJson(consensus_->Counters());
    j["vehicle_state"] = CountersJson(states_->Counters());
    j["observation"] = CountersJson(obs_->Counters());
    j["nan_estimates"] = nan_estimates_;
    j["round_timeouts"] = rounds_.round_timeouts();
    j["accepted_beyond_range"] = accepted_beyond_range_;
    j["radio_range"] = network_range_ ? "network" : "app";
    j["states_used_beyond_range"] = states_beyond_range_;
    j["steps"] = steps_;
    // Own write -> last expected packet (includes the skew of neighbours that started later).
    j["round_latency_us"] = round_us_.Json();
    // Latest write of the round (own or expected neighbour's, from the send stamps) -> last packet.
    j["round_latency_after_last_write_us"] = round_after_last_write_us_.Json();
    j["admission"] = {{"observation", obs_admission_.Json()},
                      {"vehicle_state", state_admission_.Json()},
                      {"consensus",
                       {{"outside_window", rounds_.outside_window()},
                        {"foreign_writer", rounds_.foreign_writer()},
                        {"rebound", rounds_.rebound()},
                        {"duplicates", rounds_.duplicates()},
                        {"conflicts", rounds_.conflicts()},
                        {"conflicted_unused", rounds_.conflicted_unused()}}},
                      {"clock_foreign_writer", lockstep_.foreign_ticks()}};
    j["estimator_counters"] = {{"other_epoch", estimator_.counters().other_epoch},
                               {"stale_round", estimator_.counters().stale_round},
                               {"malformed", estimator_.counters().malformed}};
    WriteRunFile(args_, "counters-v" + std::to_string(id_) + ".json", j.dump(2));
    return 0;
  }

 private:
  core::TimePoint Deadline() const { return rounds_.deadline(); }

  /// Vehicle states are reliable: a sender this estimator stopped waiting for (out of the live set
  /// after a timeout) may still have states in repair when the stop tick comes. They are taken here
  /// (at most kExitRepairLimit of wall time, until every sender's count reaches the best-served sender's), so
  /// the per-link "received" counts what DDS delivered, not how far the reader had drained at exit.
  /// Returns {"sender": samples that arrived here} (late steps, rejected by admission, count too).
  /// Not with --radio-range network: there a link carries only the steps it was in range.
  nlohmann::json DrainStates() {
    nlohmann::json drained = nlohmann::json::object();
    if (network_range_) return drained;
    const auto before = states_->Counters();
    const auto until = service::Now() + kExitRepairLimit;
    auto behind = [&] {
      const auto c = states_->Counters();
      if (c.size() + 1 < n_) return true;  // a sender never heard at all
      std::uint64_t best = 0;
      for (const auto& [sender, k] : c) best = std::max(best, k.received);
      for (const auto& [sender, k] : c) {
        if (k.received < best) return true;
      }
      return false;
    };
    while (behind() && service::Now() < until && !StopRequested()) {
      auto got =
          states_->WaitTake(std::min<std::chrono::nanoseconds>(Remaining(until), std::chrono::milliseconds(100)));
      if (!got.ok()) break;
    }
    for (const auto& [sender, k] : states_->Counters()) {
      const auto it = before.find(sender);
      const std::uint64_t was = it == before.end() ? 0 : it->second.received;
      if (k.received > was) drained[std::to_string(sender)] = k.received - was;
    }
    return drained;
  }

  void StepOnce(const transport::ClockTickPacket& tick) {
    const std::uint64_t k = tick.step;
    ++steps_;
    rounds_.BeginStep(k, clock_.Now());  // every wait of this step shares its deadline
    std::optional<ObservationPacket> obs;
    WaitUntil(
        Deadline(),
        [&](std::chrono::nanoseconds t) {
          auto got = obs_->WaitTake(t);
          if (!got.ok()) return;
          for (auto& o : got.value()) {
            if (o.header.sender == id_ && o.step == k) obs = o;
          }
        },
        [&] { return obs.has_value(); });
    if (!obs) {
      std::cerr << "swarmtrack-estimator: no observation for step " << k << "\n";
      return;
    }
    Trace(who_, "obs", k);
    range_->SetOwnPosition(obs->gps_position);
    if (network_range_ && !network_range_->Update(k, Deadline())) {
      std::cerr << "swarmtrack-estimator: no ground truth for step " << k << ": waiting for every live vehicle\n";
    }
    // Whom this step waits for: every live vehicle, or with the range in the network those the
    // truth puts within C_r (the others' packets are dropped by the network).
    auto expected = [&](VehicleId j) { return !network_range_ || network_range_->Reachable(j); };
    // A used message from a sender beyond C_r: by the reported positions (app), by the truth (network).
    auto beyond = [&](VehicleId j, const Vec3& sender_position) {
      return network_range_ ? !network_range_->Reachable(j) : !range_->InRange(sender_position);
    };
    // The state read of the step (radio::HopSchedule): what the delay makes due by then comes out.
    const core::TimePoint step_start{std::chrono::nanoseconds(tick.sim_time_ns)};
    if (hops_) run_clock_->Set(hops_->State(step_start).needed.time_since_epoch().count());
    // States of step k from every other live vehicle (in range or not).
    std::set<VehicleId> fresh;
    {
      std::vector<VehicleStatePacket> later;
      for (auto& s : early_states_) {
        if (s.step < k && late_states_heard_) table_.Update(s, k);
        if (s.step == k) {
          if (network_range_ && beyond(s.header.sender, s.position)) ++states_beyond_range_;
          table_.Update(s, k);
          fresh.insert(s.header.sender);
        } else if (s.step > k) {
          later.push_back(s);
        }
      }
      early_states_.swap(later);
    }
    WaitUntil(
        Deadline(),
        [&](std::chrono::nanoseconds t) {
          auto got = states_->WaitTake(t);
          if (!got.ok()) return;
          for (auto& s : got.value()) {
            if (s.step > k) early_states_.push_back(s);  // a sample of a later step (e.g. a duplicate) is kept for it
            if (s.step < k && late_states_heard_) table_.Update(s, k);  // delayed on the run clock: heard now
            if (s.step != k) continue;
            if (network_range_ && beyond(s.header.sender, s.position)) ++states_beyond_range_;
            table_.Update(s, k);
            fresh.insert(s.header.sender);
          }
        },
        [&] { return rounds_.StatesMissing(expected) == 0; });
    rounds_.EndStateWait(expected);  // whoever sent no state is dropped until it is heard again
    Trace(who_, "states", k);
    sensing::SensorReading reading;
    reading.target_visible = obs->target_visible;
    reading.bearing_rad = obs->bearing_rad;
    reading.yaw_rad = obs->yaw_rad;
    reading.gps_position = obs->gps_position;
    ConsensusPacket packet = estimator_.BeginStep(k, reading, table_.Degree(reading.gps_position, k));
    const int rounds = estimator_.rounds_per_step();
    for (int round = 0; round < rounds; ++round) {
      const auto round_start = clock_.Now();
      packet.send_mono_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(round_start.time_since_epoch()).count();
      (void)out_->Write(packet);
      rounds_.BeginRound(packet, round_start);
      if (hops_) run_clock_->Set(hops_->Round(step_start, round).needed.time_since_epoch().count());  // its read
      // Wake when every missing packet can have arrived: one wake-up per round, not one per packet
      // (each a context switch; with 3n+1 processes on 2 cores they were much of a round's time).
      // Nothing completes the round before that many samples arrived, so this never waits longer.
      auto poll = [&](std::chrono::nanoseconds t) {
        auto got = consensus_->WaitTake(std::max<std::size_t>(rounds_.Missing(), 1), t);
        if (!got.ok()) return;
        for (auto& p : got.value()) rounds_.Deliver(p);
      };
      WaitUntil(Deadline(), poll, [&] { return rounds_.Missing() == 0; });
      const auto result = rounds_.EndRound(clock_.Now());
      if (result.latency_us) round_us_.Add(*result.latency_us);
      if (result.after_last_write_us) round_after_last_write_us_.Add(*result.after_last_write_us);
      // Independent check of the radio filter: nothing accepted may come from beyond C_r.
      for (const auto& p : result.inbox) {
        if (beyond(p.header.sender, p.sender_position)) ++accepted_beyond_range_;
      }
      Trace(who_, "round", k);
      auto next = estimator_.Advance(result.inbox);
      if (next) packet = *next;
    }
    rounds_.EndStep();
    const auto& e = estimator_.estimate();
    TargetEstimatePacket out;
    out.header.sender = id_;
    out.header.sequence = ++est_sequence_;
    out.header.stamp_ns = tick.sim_time_ns;
    out.target = kWorldTarget;
    out.step = k;
    out.valid = e.valid;
    out.stage = e.stage;
    if (e.valid) {
      out.position = e.position;
      out.velocity = e.velocity;
      out.covariance = e.covariance;
      if (!e.position.allFinite()) ++nan_estimates_;
    }
    (void)est_->Write(out);
    (void)shared_->Write(out);
  }

  ServiceArgs args_;
  scenario::Scenario sc_;
  VehicleId id_;
  std::size_t n_;
  estimation::VehicleEstimator estimator_;
  estimation::ConsensusRounds rounds_;  ///< timing, liveness and admission of the consensus rounds
  core::SteadyClock& clock_ = core::SteadyClock::Instance();
  protocol::NeighbourTable table_;
  std::shared_ptr<transport::RadioRange> range_;
  static constexpr double kNoRange = 1e300;   ///< table range with --radio-range network
  std::optional<NetworkRange> network_range_;  ///< --radio-range network: whom to wait for
  std::shared_ptr<transport::RunClock> run_clock_;  ///< the radio readers' run time (set per hop, see hops_)
  Participant lockstep_;
  std::unique_ptr<transport::Reader<ObservationPacket>> obs_;
  std::unique_ptr<transport::Reader<VehicleStatePacket>> states_;
  std::unique_ptr<transport::Reader<ConsensusPacket>> consensus_;
  std::unique_ptr<transport::Writer<ConsensusPacket>> out_;
  std::unique_ptr<transport::Writer<TargetEstimatePacket>> est_;
  std::unique_ptr<transport::Writer<TargetEstimatePacket>> shared_;  ///< swarmtrack/target_estimate
  service::StepAdmission<ObservationPacket> obs_admission_{id_, 0, {.behind = 0, .ahead = 1}, &rounds_.step()};
  service::StepAdmission<VehicleStatePacket> state_admission_{
      kInvalidVehicle, n_, {.behind = RunClockDelaySteps(args_, sc_), .ahead = 1}, &rounds_.step()};
  std::vector<VehicleStatePacket> early_states_;  // taken during an earlier step
  /// Lockstep with a radio delay: a state of an earlier step is heard at the step it comes due (as
  /// sim::Simulation hears it), not dropped as stale.
  bool late_states_heard_ = sc_.radio.has_delay() && !args_.realtime;
  /// Lockstep with a radio delay: the run time of each hop of a step (the states' read, each round's
  /// read), the schedule sim::Simulation follows.
  std::optional<radio::HopSchedule> hops_ =
      late_states_heard_ ? std::optional<radio::HopSchedule>(sim::HopScheduleOf(sc_)) : std::nullopt;
  std::uint64_t est_sequence_ = 0;
  std::uint64_t nan_estimates_ = 0;
  std::uint64_t accepted_beyond_range_ = 0;
  std::uint64_t states_beyond_range_ = 0;  ///< --radio-range network: states used from beyond C_r
  std::uint64_t steps_ = 0;
  LatencySamples round_us_;                   ///< wall time of each complete round: own write -> last expected packet
  LatencySamples round_after_last_write_us_;  ///< latest write of the round -> last expected packet
  std::ofstream dump_;
  std::string who_ = "estimator-" + std::to_string(id_);
  std::string error_;
  Heartbeat heartbeat_;  ///< last: its thread reads the endpoints above
};

}  // namespace

int main(int argc, char** argv) {
  return swarmtrack::service::RunVehicleService<EstimatorService>(
      argc, argv, "swarmtrack-estimator", [](CLI::App& app, swarmtrack::service::ServiceArgs* args) {
        app.add_option("--estimate-readers", args->estimate_readers,
                       "readers of the target estimates outside this run to wait for before the first step (a "
                       "chameleon fusing this swarm's estimates, started first: estimates written before its "
                       "reader matched never reach it)")
            ->check(CLI::Range(0, swarmtrack::service::kMaxEstimateReaders));
      });
}
