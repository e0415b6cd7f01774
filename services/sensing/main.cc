// swarmtrack-sensing --vehicle N --scenario FILE: one vehicle's camera, magnetometer and GPS.
// Per step: ground truth (from the world) -> sensing::Sense -> ObservationPacket (to its own
// estimator) and VehicleStatePacket (broadcast; mode and centre from its estimator's last estimate).

#include <cmath>
#include <iostream>

#include "swarmtrack/service/heartbeat.h"
#include "swarmtrack/service/service.h"
#include "swarmtrack/sim/process_steps.h"
#include "swarmtrack/sim/simulation.h"

using namespace swarmtrack;            // NOLINT
using namespace swarmtrack::service;   // NOLINT
using transport::GroundTruthPacket;
using protocol::ObservationPacket;
using protocol::TargetEstimatePacket;
using protocol::VehicleStatePacket;

namespace {

class SensingService {
 public:
  SensingService(const ServiceArgs& args, const scenario::Scenario& sc, transport::Transport& t)
      : args_(args),
        sc_(sc),
        id_(static_cast<VehicleId>(args.vehicle)),
        sensing_(sc_, sim::RunSeed(sc.seed, 0), id_),
        lockstep_(t, {id_, transport::ProcessKind::kSensing}),
        heartbeat_(t, {id_, transport::ProcessKind::kSensing}) {
    transport::EndpointOptions data{.topic = std::nullopt, .qos = LockstepDataQos()};
    Endpoints endpoints(t);
    truth_ = endpoints.Reader<GroundTruthPacket>({.topic = std::nullopt, .qos = StepDataReaderQos()});
    estimates_ = endpoints.Reader<TargetEstimatePacket>(
        {.topic = VehicleTopic(transport::MessageTraits<TargetEstimatePacket>::kTopic, id_),
         .qos = StepDataReaderQos()});
    obs_ = endpoints.Writer<ObservationPacket>(
        {.topic = VehicleTopic(transport::MessageTraits<ObservationPacket>::kTopic, id_), .qos = std::nullopt});
    state_ = endpoints.Writer<VehicleStatePacket>(data);
    error_ = SetupError(endpoints, lockstep_);
    if (!error_.empty()) return;
    heartbeat_.Count(*truth_);
    heartbeat_.Count(*estimates_);
    heartbeat_.Count(*obs_);
    heartbeat_.Count(*state_);
    lockstep_.SetHeartbeat(&heartbeat_);
    if (!heartbeat_.ok())
      std::cerr << "swarmtrack-sensing: vehicle " << id_ << ": no heartbeats: " << heartbeat_.error() << "\n";
    heartbeat_.Start();
    estimate_admission_.Install(*estimates_);
    truth_->SetValidator([this](const GroundTruthPacket& p, std::string* why) {
      if (p.header.sender != protocol::kWorldSender) return (*why = "not from the world", false);
      if (p.target_count < 1 || p.target_count > transport::kMaxTruthTargets ||
          p.vehicle_count > transport::kMaxTruthVehicles)
        return (*why = "bad counts", false);
      if (p.step < last_truth_step_) return (*why = "replayed or duplicate step", false);
      for (std::size_t i = 0; i < p.target_count; ++i) {
        if (!p.targets[i].position.allFinite() || p.targets[i].position.cwiseAbs().maxCoeff() > 1e7)
          return (*why = "target position not finite or out of range", false);
      }
      for (std::size_t i = 0; i < p.vehicle_count; ++i) {
        const auto& v = p.vehicles[i];
        if (!v.position.allFinite() || !v.velocity.allFinite() || !std::isfinite(v.yaw_rad) ||
            v.position.cwiseAbs().maxCoeff() > 1e7)
          return (*why = "vehicle state not finite or out of range", false);
      }
      last_truth_step_ = p.step + 1;
      return true;
    });
  }
  const std::string& error() const { return error_; }

  int Run() {
    const auto n = static_cast<std::size_t>(sc_.vehicles);
    const auto deadline = service::Now() + core::Seconds(args_.discovery_timeout_s);
    if (!WaitMatched("swarmtrack-sensing", Concat(lockstep_.Checks(), {Readers("observation", *obs_, args_.ExpectedReaders(1)),
                                            Readers("vehicle_state", *state_, args_.ExpectedReaders(2 * n)),
                                            Writers("ground_truth", *truth_, 1), Writers("target_estimate", *estimates_, 1)}),
                     deadline)) {
      return StopRequested() ? 0 : 1;
    }
    heartbeat_.SetState(transport::ProcessState::kRunning);
    lockstep_.Run([this](const transport::ClockTickPacket& tick) { StepOnce(tick); });
    // States lost on the wire and not yet resent die with this writer; the readers get them if it
    // waits (the estimators drain late states as long).
    if (!StopRequested()) AwaitAcknowledged("swarmtrack-sensing", "vehicle_state", *state_);
    heartbeat_.Stop();
    nlohmann::json j;
    j["vehicle"] = id_;
    j["ground_truth"] = CountersJson(truth_->Counters());
    j["target_estimate"] = CountersJson(estimates_->Counters());
    j["admission"] = {{"target_estimate", estimate_admission_.Json()},
                      {"clock_foreign_writer", lockstep_.foreign_ticks()}};
    WriteRunFile(args_, "counters-sensing-v" + std::to_string(id_) + ".json", j.dump(2));
    return 0;
  }

 private:
  void StepOnce(const transport::ClockTickPacket& tick) {
    const std::uint64_t k = tick.step;
    current_step_ = k;
    const auto deadline = StepDeadline(args_, sc_.dt_s, 0.2);
    std::optional<GroundTruthPacket> truth;
    WaitUntil(
        deadline,
        [&](std::chrono::nanoseconds t) {
          auto got = truth_->WaitTake(t);
          if (!got.ok()) return;
          for (auto& g : got.value()) {
            if (g.step == k) truth = g;
          }
        },
        [&] { return truth.has_value(); });
    if (!truth || id_ >= truth->vehicle_count || truth->vehicles[id_].vehicle != id_) {
      std::cerr << "swarmtrack-sensing: no ground truth for step " << k << "\n";
      return;
    }
    // The state broadcast carries the estimate of the previous step (as in sim::Simulation).
    if (k > 0 && estimator_alive_) {
      const bool got = WaitUntil(
          deadline,
          [&](std::chrono::nanoseconds t) { TakeEstimates(t); },
          [&] { return last_estimate_ && last_estimate_->step + 1 >= k; });
      if (!got) estimator_alive_ = false;
    } else {
      TakeEstimates(std::chrono::nanoseconds(0));
    }
    const auto& v = truth->vehicles[id_];
    // The estimate after step k - 1, or none (the estimator is late, dead or not started).
    estimation::TargetEstimate previous;
    if (last_estimate_ && last_estimate_->step + 1 == k) previous = sim::EstimateFromPacket(*last_estimate_);
    const auto out = sensing_.Step(k, tick.sim_time_ns, control::MultirotorState{v.position, v.velocity, v.yaw_rad},
                                   truth->targets[0].position, previous);
    (void)obs_->Write(out.observation);
    (void)state_->Write(out.state);
  }

  void TakeEstimates(std::chrono::nanoseconds t) {
    auto got = estimates_->WaitTake(t);
    if (!got.ok()) return;
    for (auto& e : got.value()) {
      if (e.header.sender != id_) continue;
      if (last_estimate_ && e.step < last_estimate_->step) continue;
      last_estimate_ = e;
      estimator_alive_ = true;
    }
  }

  ServiceArgs args_;
  scenario::Scenario sc_;
  VehicleId id_;
  sim::SensingProcess sensing_;
  Participant lockstep_;
  std::unique_ptr<transport::Reader<GroundTruthPacket>> truth_;
  std::unique_ptr<transport::Reader<TargetEstimatePacket>> estimates_;
  std::unique_ptr<transport::Writer<ObservationPacket>> obs_;
  std::unique_ptr<transport::Writer<VehicleStatePacket>> state_;
  std::optional<TargetEstimatePacket> last_estimate_;
  bool estimator_alive_ = true;
  std::uint64_t last_truth_step_ = 0;
  std::uint64_t current_step_ = 0;
  // The estimate of step k - 1 is read at step k (and a slow step may leave one older still).
  service::StepAdmission<TargetEstimatePacket> estimate_admission_{id_, 0, {.behind = 2, .ahead = 1}, &current_step_};
  std::string error_;
  Heartbeat heartbeat_;  ///< last: its thread reads the endpoints above
};

}  // namespace

int main(int argc, char** argv) {
  return swarmtrack::service::RunVehicleService<SensingService>(argc, argv, "swarmtrack-sensing");
}
