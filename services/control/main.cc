// swarmtrack-control --vehicle N --scenario FILE: one vehicle's guidance.
// Per step k: own TargetEstimatePacket(k), VehicleStatePacket(k) of every vehicle (own = GPS;
// the others through the radio -> NeighbourTable) -> control::VehicleController::Compute ->
// SetpointPacket(k) to the plant (in swarmtrack-world).

#include <iostream>
#include <set>

#include "swarmtrack/service/heartbeat.h"
#include "swarmtrack/service/service.h"
#include "swarmtrack/sim/process_steps.h"
#include "swarmtrack/sim/simulation.h"

using namespace swarmtrack;            // NOLINT
using namespace swarmtrack::service;   // NOLINT
using protocol::TargetEstimatePacket;
using protocol::VehicleStatePacket;
using transport::SetpointPacket;

namespace {

class ControlService {
 public:
  ControlService(const ServiceArgs& args, const scenario::Scenario& sc, transport::Transport& t)
      : args_(args),
        sc_(sc),
        id_(static_cast<VehicleId>(args.vehicle)),
        n_(static_cast<std::size_t>(sc.vehicles)),
        // --radio-range network: the network applies C_r; the neighbours are those heard this step
        // (the lockstep step waits for every reachable one), not those heard within the timeout: a
        // stale entry of a vehicle now out of range would count in the consensus degree.
        control_(sc, sim::RunSeed(sc.seed, 0), id_, args.radio_in_network ? kNoRange : sc.radio.range_m,
                 args.radio_in_network
                     ? 0U
                     : static_cast<std::uint64_t>(std::llround(sc.radio.neighbour_timeout_s / sc.dt_s))),
        range_(sc.radio.range_m),
        run_clock_(t.run_clock()),
        lockstep_(t, {id_, transport::ProcessKind::kControl}),
        heartbeat_(t, {id_, transport::ProcessKind::kControl}) {
    if (args.radio_in_network) network_range_.emplace(t, id_, sc.radio.range_m);
    Endpoints endpoints(t);
    estimates_ = endpoints.Reader<TargetEstimatePacket>(
        {.topic = VehicleTopic(transport::MessageTraits<TargetEstimatePacket>::kTopic, id_),
         .qos = StepDataReaderQos()});
    states_ = endpoints.Reader<VehicleStatePacket>({.topic = std::nullopt, .qos = StepDataReaderQos()});
    setpoints_ = endpoints.Writer<SetpointPacket>();
    error_ = SetupError(endpoints, lockstep_, network_range_);
    if (!error_.empty()) return;
    heartbeat_.Count(*estimates_);
    heartbeat_.Count(*states_);
    heartbeat_.Count(*setpoints_);
    lockstep_.SetHeartbeat(&heartbeat_);
    if (!heartbeat_.ok())
      std::cerr << "swarmtrack-control: vehicle " << id_ << ": no heartbeats: " << heartbeat_.error() << "\n";
    heartbeat_.Start();
    for (std::size_t j = 0; j < n_; ++j) alive_.insert(static_cast<VehicleId>(j));
    estimate_admission_.Install(*estimates_);
    state_admission_.Install(*states_);
    // Arrival (before the emulated loss): whom to wait for must not depend on the loss draw.
    states_->SetFilter([this](const VehicleStatePacket& p) {
      state_seen_[p.header.sender] = std::max(state_seen_[p.header.sender], p.step + 1);
      return true;
    });
    // Lockstep with a radio delay: a state the delay makes due after its own step has arrived (nothing
    // waits for it); it is heard at the step it comes due (transport::Reader::SetLateHook).
    states_->SetLateHook([this](const VehicleStatePacket& p) {
      state_seen_[p.header.sender] = std::max(state_seen_[p.header.sender], p.step + 1);
    });
    // The states' hop of a step on the run clock, as the estimator's and sim::Simulation's.
    if (hops_) states_->SetHopSchedule([s = *hops_](const VehicleStatePacket& p) { return sim::StateHop(s, p); });
    const double loss = args.loss >= 0.0 ? args.loss : sc.radio.loss;
    if (loss > 0.0 || sc.radio.loss_per_m > 0.0) {
      // The estimator's loss on the same links: in the simulator the two share one neighbour table.
      // The own state crosses no radio: never lost.
      auto m = StateLoss(sc, id_, loss);
      m.probability_of = [own = id_, loss](const VehicleStatePacket& p) { return p.header.sender == own ? 0.0 : loss; };
      states_->SetLoss(std::move(m));
    }
  }
  const std::string& error() const { return error_; }

  int Run() {
    const auto deadline = service::Now() + core::Seconds(args_.discovery_timeout_s);
    std::vector<MatchCheck> extra;
    if (network_range_) extra.push_back(network_range_->Check());
    if (!WaitMatched("swarmtrack-control", Concat(Concat(lockstep_.Checks(), std::move(extra)), {Writers("target_estimate", *estimates_, 1),
                                            Writers("vehicle_state", *states_, n_), Readers("setpoint", *setpoints_, 1)}),
                     deadline)) {
      return StopRequested() ? 0 : 1;
    }
    heartbeat_.SetState(transport::ProcessState::kRunning);
    lockstep_.Run([this](const transport::ClockTickPacket& tick) { StepOnce(tick); });
    heartbeat_.Stop();
    nlohmann::json j;
    j["vehicle"] = id_;
    j["vehicle_state"] = CountersJson(states_->Counters());
    j["target_estimate"] = CountersJson(estimates_->Counters());
    j["radio_range"] = network_range_ ? "network" : "app";
    j["accepted_beyond_range"] = accepted_beyond_range_;
    j["admission"] = {{"vehicle_state", state_admission_.Json()},
                      {"target_estimate", estimate_admission_.Json()},
                      {"clock_foreign_writer", lockstep_.foreign_ticks()}};
    WriteRunFile(args_, "counters-control-v" + std::to_string(id_) + ".json", j.dump(2));
    return 0;
  }

 private:
  core::TimePoint Deadline() const { return StepDeadline(args_, sc_.dt_s, 0.7); }

  void StepOnce(const transport::ClockTickPacket& tick) {
    const std::uint64_t k = tick.step;
    current_step_ = k;
    // The step's state read (radio::HopSchedule): what the radio delay makes due by then is heard.
    if (hops_) {
      const core::TimePoint step_start{std::chrono::nanoseconds(tick.sim_time_ns)};
      run_clock_->Set(hops_->State(step_start).needed.time_since_epoch().count());
    }
    if (network_range_ && !network_range_->Update(k, Deadline())) {
      std::cerr << "swarmtrack-control: no ground truth for step " << k << ": waiting for every live vehicle\n";
    }
    // Whom this step waits for: itself and every live vehicle, or with the range in the network
    // those the truth puts within C_r (the others' states are dropped by the network).
    auto expected = [&](VehicleId j) { return j == id_ || !network_range_ || network_range_->Reachable(j); };
    std::map<VehicleId, VehicleStatePacket> states;
    std::vector<VehicleStatePacket> late;  // of earlier steps, due now (radio delay on the run clock)
    std::optional<TargetEstimatePacket> estimate;
    {
      std::vector<VehicleStatePacket> later;
      for (auto& s : early_states_) {
        if (s.step == k) states[s.header.sender] = s;
        if (s.step > k) later.push_back(s);
      }
      early_states_.swap(later);
    }
    auto complete = [&] {
      if (estimator_alive_ && !estimate) return false;
      for (VehicleId j : alive_) {
        if (expected(j) && state_seen_[j] < k + 1) return false;
      }
      return true;
    };
    // Take what is there; if something is still missing, block on the reader it comes from (each
    // missing item is needed anyway, so waiting for any one of them never wastes time).
    const bool all = WaitUntil(
        Deadline(),
        [&](std::chrono::nanoseconds t) {
          if (auto got = states_->Take(); got.ok()) {
            for (auto& s : got.value()) {
              if (s.step == k) states[s.header.sender] = s;
              if (s.step > k) early_states_.push_back(s);  // e.g. a duplicate that came early: keep it
              if (s.step < k && late_states_heard_) late.push_back(s);
            }
          }
          if (auto e = estimates_->Take(); e.ok()) {
            for (auto& p : e.value()) {
              if (p.header.sender == id_ && p.step == k) estimate = p;
            }
          }
          if (t.count() == 0 || complete()) return;
          if (estimator_alive_ && !estimate) {
            (void)estimates_->Wait(t);
          } else {
            (void)states_->Wait(t);
          }
        },
        complete);
    if (!all) {
      if (!estimate) estimator_alive_ = false;
      for (auto it = alive_.begin(); it != alive_.end();) {
        if (expected(*it) && state_seen_[*it] < k + 1) {
          it = alive_.erase(it);
        } else {
          ++it;
        }
      }
    }
    if (estimate) estimator_alive_ = true;
    for (const auto& [j, seen] : state_seen_) {
      if (seen == k + 1) alive_.insert(j);
    }
    auto own = states.find(id_);
    if (own == states.end()) {
      std::cerr << "swarmtrack-control: no own state for step " << k << (all ? "" : " before the step's deadline")
                << " (last vehicle_state rejected: " << states_->LastRejection() << ")\n";
      return;
    }
    const Vec3 gps = own->second.position;
    range_.SetOwnPosition(gps);
    for (const auto& s : late) {
      if (s.header.sender != id_ && (network_range_ || range_.InRange(s.position))) control_.Hear(s, k);
    }
    for (const auto& [j, s] : states) {
      if (j == id_) continue;
      if (network_range_) {
        // No filter here: the network applied C_r; a state that crossed it from beyond is counted.
        if (!network_range_->Reachable(j)) ++accepted_beyond_range_;
        control_.Hear(s, k);
      } else if (range_.InRange(s.position)) {
        control_.Hear(s, k);
      }
    }
    estimation::TargetEstimate own_estimate;
    if (estimate) own_estimate = sim::EstimateFromPacket(*estimate);
    const control::Setpoint sp = control_.Compute(k, gps, own_estimate, sc_.dt_s);
    SetpointPacket p = EncodeSetpoint(sp);
    p.header.sender = id_;
    p.header.sequence = ++sequence_;
    p.header.stamp_ns = tick.sim_time_ns;
    p.vehicle = id_;
    p.step = k;
    (void)setpoints_->Write(p);
  }

  ServiceArgs args_;
  scenario::Scenario sc_;
  VehicleId id_;
  std::size_t n_;
  sim::ControlProcess control_;
  transport::RadioRange range_;
  static constexpr double kNoRange = 1e300;   ///< table range with --radio-range network
  std::optional<NetworkRange> network_range_;  ///< --radio-range network: whom to wait for
  std::uint64_t accepted_beyond_range_ = 0;    ///< --radio-range network: states used from beyond C_r
  std::shared_ptr<transport::RunClock> run_clock_;  ///< the states reader's run time (see hops_)
  Participant lockstep_;
  std::unique_ptr<transport::Reader<TargetEstimatePacket>> estimates_;
  std::unique_ptr<transport::Reader<VehicleStatePacket>> states_;
  std::unique_ptr<transport::Writer<SetpointPacket>> setpoints_;
  std::set<VehicleId> alive_;
  bool late_states_heard_ = sc_.radio.has_delay() && !args_.realtime;  ///< see states_->SetLateHook
  /// Lockstep with a radio delay: when a step's states are sent and read on the run clock.
  std::optional<radio::HopSchedule> hops_ =
      late_states_heard_ ? std::optional<radio::HopSchedule>(sim::HopScheduleOf(sc_)) : std::nullopt;
  std::map<VehicleId, std::uint64_t> state_seen_;  // 1 + newest step of a state that arrived (before loss)
  std::uint64_t current_step_ = 0;
  service::StepAdmission<TargetEstimatePacket> estimate_admission_{id_, 0, {.behind = 0, .ahead = 1}, &current_step_};
  service::StepAdmission<VehicleStatePacket> state_admission_{
      kInvalidVehicle, n_, {.behind = RunClockDelaySteps(args_, sc_), .ahead = 1}, &current_step_};
  bool estimator_alive_ = true;
  std::vector<VehicleStatePacket> early_states_;  // taken during an earlier step
  std::uint64_t sequence_ = 0;
  std::string error_;
  Heartbeat heartbeat_;  ///< last: its thread reads the endpoints above
};

}  // namespace

int main(int argc, char** argv) {
  return swarmtrack::service::RunVehicleService<ControlService>(argc, argv, "swarmtrack-control");
}
