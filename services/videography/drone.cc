// swarmtrack-videography-drone --vehicle D --scenario scenarios/videography/F.toml [--realtime]
//
// One videography drone's control (0-based D): waits for the planner's assignment (transient-local:
// it may start late), then per TargetPrediction of step k (its sensing process's prediction of the
// car over the horizon, from the world's motion capture: swarmtrack-videography-sensing) runs its
// DroneControl step (common/videography/flight_steps.h: the same class as `swarmtrack simulate`):
// the viewpoint MPC with the peers' predictions, then its plant, and publishes its state x_k, input
// and predicted trajectory x_{k+1..k+N} (PredictedTrajectory, reliable, transient-local).
// Peers (§IV, asynchronous): step k uses each peer's prediction of step k-1, shifted one step. In
// lockstep that prediction exists before the world publishes step k (the world waited for it), so
// the drone waits only for its delivery, at most --lease; in real time it takes whatever it last
// received (older predictions shifted by their age) and never waits. A prediction that did not
// come in time is counted (late_peer_predictions) and the last one received is used instead.
// --loss P drops each peer prediction with probability P (the radio loss emulation of the other
// services, keyed by the packet; counted: peer_predictions_lost), to show a drone keeps its
// clearance on stale predictions.
// The prediction of the last step carries stop: the drone answers with its final state and exits
// once the world and so every sensing process is gone (its acknowledgement: the world exits when
// it has every final state).
// Matching counts its own participant's endpoints (its peer reader ignores their samples).
// Exit: 0 done, 1 transport failure or no assignment, 2 bad arguments or scenario.

#include <iostream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "common.h"

using namespace swarmtrack;  // NOLINT
namespace sv = swarmtrack::service::videography;
namespace vg = swarmtrack::videography;

namespace {
constexpr const char* kName = "swarmtrack-videography-drone";
}

namespace {
int Run(const service::ServiceArgs& args, const sv::VideographyOptions& /*opt*/, const vg::VideographyScenario& sc,
        transport::Transport& t) {
  const auto self = static_cast<VehicleId>(args.vehicle);
  const auto drones = static_cast<std::size_t>(sc.drones);
  service::Endpoints endpoints(t);
  auto trr = endpoints.Reader<protocol::TargetPredictionPacket>({.topic = std::nullopt, .qos = sv::PredictionQos()});
  auto pw = endpoints.Writer<protocol::PredictedTrajectoryPacket>({.topic = std::nullopt, .qos = sv::TrajectoryQos()});
  auto pr = endpoints.Reader<protocol::PredictedTrajectoryPacket>(
      {.topic = std::nullopt, .qos = sv::TrajectoryQos(), .ignore_own_participant = true});
  if (!endpoints.ok()) return (std::cerr << kName << ": " << endpoints.error() << "\n", 1);
  auto& targets = *trr;
  auto& mine = *pw;
  auto& peers_r = *pr;
  // About 1 Hz from here on, as every process of the swarm (after the endpoints: it reads them).
  service::Heartbeat heartbeat(t, {self, transport::ProcessKind::kControl});
  heartbeat.Count(targets);
  heartbeat.Count(mine);
  heartbeat.Count(peers_r);
  if (!heartbeat.ok()) std::cerr << kName << ": no heartbeats: " << heartbeat.error() << "\n";
  heartbeat.Start();
  targets.SetValidator(
      [](const protocol::TargetPredictionPacket& p, std::string* why) { return protocol::IsValid(p, why); });
  // Every drone's sensing writes the topic (one instance each): keep only its own drone's.
  targets.SetFilter([self](const protocol::TargetPredictionPacket& p) { return p.header.sender == self; });
  peers_r.SetValidator([drones, self](const protocol::PredictedTrajectoryPacket& p, std::string* why) {
    if (!protocol::IsValid(p, why)) return false;
    if (p.header.sender >= drones || p.header.sender == self) return (*why = "not a peer drone", false);
    return true;
  });
  // Emulated radio loss of the peers' predictions (--loss P), keyed like the other services' radio
  // loss (seed, channel, sender, receiver, header.sequence): whether a prediction is lost depends on
  // the packet only. Arrival is noted before the loss (the filter runs first), so that in lockstep a
  // drone does not wait for a prediction that arrived and was lost.
  std::vector<std::uint64_t> arrived(drones, 0);  // per peer: 1 + newest step that arrived
  peers_r.SetFilter([&arrived](const protocol::PredictedTrajectoryPacket& p) {
    auto& a = arrived[p.header.sender];
    a = std::max<std::uint64_t>(a, p.step + 1);
    return true;
  });
  if (args.loss > 0.0) {
    transport::LossModel<protocol::PredictedTrajectoryPacket> m;
    m.seed = sv::PredictionLossSeed(sc);
    m.receiver = self;
    m.probability = std::min(1.0, args.loss);
    m.channel = sv::kPredictionChannel;
    m.packet_id = [](const protocol::PredictedTrajectoryPacket& p) { return p.header.sequence; };
    peers_r.SetLoss(std::move(m));
  }
  auto schedules = sv::AwaitAssignment(kName, t, sc, sv::After(args.discovery_timeout_s));
  if (!schedules) return service::StopRequested() ? 0 : 1;
  {
    // The reference paths between its shots, on the scenario's roadmap: the same function of the
    // scenario and the assignment as in `swarmtrack simulate` (FlyTrial), hence the same paths.
    const auto map = vg::Roadmap::Build(sc.obstacles, vg::RoadmapParamsOf(sc));
    const core::Status paths = map ? vg::PlanTransitions(*map.value(), &(*schedules)[self]) : map.error();
    if (!paths.ok())
      return (std::cerr << kName << ": reference paths between shots: " << paths.error().message << "\n", 2);
  }
  std::vector<service::MatchCheck> checks = {service::Writers("target prediction", targets, drones),
                                             service::Readers("trajectory", mine, drones + 1),
                                             service::Writers("peer trajectory", peers_r, drones)};
  if (!service::WaitMatched(kName, checks, sv::After(args.discovery_timeout_s)))
    return service::StopRequested() ? 0 : 1;
  heartbeat.SetState(transport::ProcessState::kRunning);

  std::optional<vg::DroneControl> control;
  vg::PeerPredictions peers(args.vehicle, sc.drones);
  std::uint64_t seq = 0, late = 0, steps = 0, next_step = 0;
  const auto take_peers = [&](std::chrono::nanoseconds timeout) {
    auto got = peers_r.WaitTake(timeout);
    if (!got) return;
    for (const auto& p : got.value()) peers.Add(vg::PredictionOf(p));
  };
  std::vector<protocol::TargetPredictionPacket> pending;
  bool done = false;
  while (!done && !service::StopRequested()) {
    if (pending.empty()) {
      auto got = targets.WaitTake(std::chrono::milliseconds(100));
      if (!got) return (std::cerr << kName << ": " << got.error().ToString() << "\n", 1);
      for (auto& p : got.value()) pending.push_back(p);
      std::sort(pending.begin(), pending.end(), [](const auto& a, const auto& b) { return a.step < b.step; });
      continue;
    }
    const protocol::TargetPredictionPacket tp = pending.front();
    pending.erase(pending.begin());
    if (tp.step < next_step) continue;                            // a duplicate
    if (args.realtime && !pending.empty() && !tp.stop) continue;  // real time: only the newest target matters
    const std::uint64_t k = tp.step;
    next_step = k + 1;
    const vg::TargetPrediction ts = vg::DecodePrediction(tp, nullptr);
    if (!control) control.emplace(sc, sc.mpc, (*schedules)[self], ts.measured.position);
    if (tp.stop) {
      if (!mine.Write(vg::EncodeStep(args.vehicle, control->Final(k), false, sc.mpc.dt_s, ++seq)).ok())
        return (std::cerr << kName << ": write failed at step " << k << "\n", 1);
      // The final state is the world's acknowledgement: stay until the world has it and is gone
      // (a sample dies with its writer), at most --lease.
      (void)service::WaitUntil(
          sv::After(args.lease_s), [&](std::chrono::nanoseconds timeout) { (void)targets.Wait(timeout); },
          [&] {
            // Every drone's sensing stays until the world is gone (which has every final state).
            auto m = targets.MatchedWriters();
            return m.ok() && m.value() == 0;
          });
      done = true;
      break;
    }
    take_peers(std::chrono::nanoseconds(0));
    // Lockstep: every peer's prediction of k-1 has been sent before this target; wait for it to
    // arrive (a lost one has arrived too). Real time: never wait.
    const auto arrived_all = [&] {
      if (peers.Complete(k)) return true;
      for (std::size_t d = 0; d < drones; ++d) {
        if (d != self && arrived[d] < k) return false;
      }
      return true;
    };
    if (!args.realtime && !arrived_all()) (void)service::WaitUntil(sv::After(args.lease_s), take_peers, arrived_all);
    const std::vector<vg::PeerPrediction> use = peers.For(k, &late);
    vg::DroneStepOutput o;
    try {
      o = control->Step(k, ts, use);
    } catch (const std::invalid_argument& e) {  // a prediction of another horizon than the MPC's
      return (std::cerr << kName << ": step " << k << ": " << e.what() << "\n", 1);
    }
    if (!mine.Write(vg::EncodeStep(args.vehicle, o, true, sc.mpc.dt_s, ++seq)).ok())
      return (std::cerr << kName << ": write failed at step " << k << "\n", 1);
    heartbeat.SetLastStep(k);
    ++steps;
  }
  heartbeat.Stop();
  const auto tt = targets.Total();
  const auto pt = peers_r.Total();
  nlohmann::json j = {{"process", kName},
                      {"drone", args.vehicle + 1},
                      {"steps", steps},
                      {"late_peer_predictions", late},
                      {"peer_predictions_lost", pt.dropped_loss},
                      {"peer_predictions_received", pt.received},
                      {"targets_rejected", tt.rejected},
                      {"peer_predictions_rejected", pt.rejected}};
  std::cout << j.dump() << std::endl;
  return 0;
}
}  // namespace

int main(int argc, char** argv) { return sv::Main(argc, argv, kName, "drone", sv::ConnectedBody(Run)); }
