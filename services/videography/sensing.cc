// swarmtrack-videography-sensing --vehicle D --scenario scenarios/videography/F.toml [--realtime]
//
// One videography drone's sensing of the target (0-based drone D, §IV): per FilmedTarget of step k
// (the world's motion capture of the car: position, heading, speed, yaw rate) it predicts the
// target over the MPC's horizon with constant speed and yaw rate in the target's body frame
// (TargetSensing, common/videography/flight_steps.h: the same class `swarmtrack simulate` steps)
// and publishes it for its drone's control (TargetPrediction, key D, reliable, transient-local,
// keep-last 32). It keeps no state between steps, so it needs no assignment and does not pace
// anyone: in lockstep the world's next target waits for the drone's step k, which needs this
// step's prediction; in real time only the newest target is forwarded.
// The last step's target carries stop: it is forwarded with stop and the process exits once its
// drone is gone (the drone's final state is the world's acknowledgement of the whole chain) or,
// at most, after --lease.
// Exit: 0 done, 1 transport failure, 2 bad arguments or scenario.

#include <algorithm>
#include <iostream>
#include <nlohmann/json.hpp>

#include "common.h"

using namespace swarmtrack;  // NOLINT
namespace sv = swarmtrack::service::videography;
namespace vg = swarmtrack::videography;

namespace {
constexpr const char* kName = "swarmtrack-videography-sensing";
}

namespace {
int Run(const service::ServiceArgs& args, const sv::VideographyOptions& /*opt*/, const vg::VideographyScenario& sc,
        transport::Transport& t) {
  const auto self = static_cast<VehicleId>(args.vehicle);
  service::Endpoints endpoints(t);
  auto trr = endpoints.Reader<protocol::FilmedTargetPacket>({.topic = std::nullopt, .qos = sv::TargetQos()});
  auto pw = endpoints.Writer<protocol::TargetPredictionPacket>({.topic = std::nullopt, .qos = sv::PredictionQos()});
  if (!endpoints.ok()) return (std::cerr << kName << ": " << endpoints.error() << "\n", 1);
  auto& targets = *trr;
  auto& out = *pw;
  // About 1 Hz from here on, as every process of the swarm (after the endpoints: it reads them).
  service::Heartbeat heartbeat(t, {self, transport::ProcessKind::kSensing});
  heartbeat.Count(targets);
  heartbeat.Count(out);
  if (!heartbeat.ok()) std::cerr << kName << ": no heartbeats: " << heartbeat.error() << "\n";
  heartbeat.Start();
  targets.SetValidator(
      [](const protocol::FilmedTargetPacket& p, std::string* why) { return protocol::IsValid(p, why); });
  // The world's target writer, and its own drone's prediction reader (every drone's control reads
  // the topic and keeps only its own instance, so all of them match).
  std::vector<service::MatchCheck> checks = {service::Writers("target", targets, 1),
                                             service::Readers("prediction", out, static_cast<std::size_t>(sc.drones))};
  if (!service::WaitMatched(kName, checks, sv::After(args.discovery_timeout_s)))
    return service::StopRequested() ? 0 : 1;
  heartbeat.SetState(transport::ProcessState::kRunning);

  const vg::TargetSensing sensing(sc.mpc);
  std::uint64_t seq = 0, steps = 0, next_step = 0;
  std::vector<protocol::FilmedTargetPacket> pending;
  std::string why;
  bool done = false;
  while (!done && !service::StopRequested()) {
    if (pending.empty()) {
      auto got = targets.WaitTake(std::chrono::milliseconds(100));
      if (!got) return (std::cerr << kName << ": " << got.error().ToString() << "\n", 1);
      for (auto& p : got.value()) pending.push_back(p);
      std::sort(pending.begin(), pending.end(), [](const auto& a, const auto& b) { return a.step < b.step; });
      continue;
    }
    const protocol::FilmedTargetPacket tp = pending.front();
    pending.erase(pending.begin());
    if (tp.step < next_step) continue;                            // a duplicate
    if (args.realtime && !pending.empty() && !tp.stop) continue;  // real time: only the newest target matters
    next_step = tp.step + 1;
    const vg::TargetPrediction prediction = tp.stop ? vg::TargetPrediction{tp.step, vg::DecodeTarget(tp), {}, {}}
                                                    : sensing.Step(tp.step, vg::DecodeTarget(tp));
    const auto p = vg::EncodePrediction(args.vehicle, prediction, tp.stop, ++seq);
    if (!p) return (std::cerr << kName << ": step " << tp.step << ": " << p.error().message << "\n", 2);
    if (!out.Write(*p).ok()) return (std::cerr << kName << ": write failed at step " << tp.step << "\n", 1);
    if (tp.stop) {
      // Stay until the drone has taken it (a transient-local sample dies with its writer): the
      // drone leaves once the world is gone, at most --lease.
      (void)service::WaitUntil(
          sv::After(args.lease_s), [&](std::chrono::nanoseconds timeout) { (void)targets.Wait(timeout); },
          [&] {
            auto m = targets.MatchedWriters();
            return m.ok() && m.value() == 0;
          });
      done = true;
      break;
    }
    heartbeat.SetLastStep(tp.step);
    ++steps;
  }
  heartbeat.Stop();
  const auto tt = targets.Total();
  nlohmann::json j = {{"process", kName},
                      {"drone", self + 1},
                      {"steps", steps},
                      {"targets_received", tt.received},
                      {"targets_rejected", tt.rejected}};
  std::cout << j.dump() << std::endl;
  return 0;
}
}  // namespace

int main(int argc, char** argv) { return sv::Main(argc, argv, kName, "sensing", sv::ConnectedBody(Run)); }
