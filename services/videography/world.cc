// swarmtrack-videography-world --scenario scenarios/videography/F.toml [--duration S] [--trial K]
//     [--json FILE] [--trace FILE] [--result FILE] [--realtime] [--lease S]
//
// The world of a videography flight: the car drives trial lap K of its model (TargetTruth, as
// `swarmtrack simulate`), and per control step k the world publishes what motion capture gives of
// it (FilmedTarget: read by every drone's sensing process, which hands its drone the prediction)
// and collects every drone's state x_k from its PredictedTrajectory, feeding the report
// (FlightMetrics, the in-process flight's own class).
// Lockstep (default): step k+1 is published once every drone's message of step k arrived (within
// --lease, else exit 1 naming the drone); a drone's step k needs its sensing's step k, so that
// message acknowledges both of the drone's processes. That is the only pacing, the drones never
// wait for each other's current step. --result FILE: the trial's result for launch --runs. The last step's target
// carries stop: the drones answer with their final state and exit. --realtime: steps at dt on the wall clock; the
// metrics use each drone's latest state, and the report counts the steps where it was not that step's (late_states) and
// the steps not observed because a drone had not been heard from at all yet (unobserved_steps).
// --recorder (launch --record): `swarmtrack record` is one more lockstep participant: the world
// starts once it announced ready (every writer matched, the assignment recorded) and publishes step
// k+1 once it also acknowledged step k, so no keep-last history can drop a sample before it was
// recorded. A recorder that does not answer within --lease is dropped and the flight goes on.
// Exit: 0 done, 1 transport failure or a lockstep drone missing, 2 bad arguments or scenario.

#include <chrono>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "common.h"

using namespace swarmtrack;  // NOLINT
namespace sv = swarmtrack::service::videography;
namespace vg = swarmtrack::videography;

namespace {
constexpr const char* kName = "swarmtrack-videography-world";

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}
}  // namespace

namespace {
int Run(const service::ServiceArgs& args, const sv::VideographyOptions& opt, const vg::VideographyScenario& sc,
        transport::Transport& t) {
  service::Endpoints endpoints(t);
  auto tw = endpoints.Writer<protocol::FilmedTargetPacket>({.topic = std::nullopt, .qos = sv::TargetQos()});
  auto tr = endpoints.Reader<protocol::PredictedTrajectoryPacket>({.topic = std::nullopt, .qos = sv::TrajectoryQos()});
  if (!endpoints.ok()) return (std::cerr << kName << ": " << endpoints.error() << "\n", 1);
  auto& targets = *tw;
  auto& trajectories = *tr;
  // About 1 Hz from here on, as every process of the swarm (after the endpoints: it reads them).
  service::Heartbeat heartbeat(t, {protocol::kWorldSender, transport::ProcessKind::kWorld});
  heartbeat.Count(targets);
  heartbeat.Count(trajectories);
  if (!heartbeat.ok()) std::cerr << kName << ": no heartbeats: " << heartbeat.error() << "\n";
  heartbeat.Start();
  const auto drones = static_cast<std::size_t>(sc.drones);
  trajectories.SetValidator([drones](const protocol::PredictedTrajectoryPacket& p, std::string* why) {
    if (!protocol::IsValid(p, why)) return false;
    if (p.header.sender >= drones) return (*why = "not a drone of this scenario", false);
    return true;
  });
  auto schedules = sv::AwaitAssignment(kName, t, sc, sv::After(args.discovery_timeout_s));
  if (!schedules) return service::StopRequested() ? 0 : 1;
  std::vector<service::MatchCheck> checks = {service::Readers("target", targets, drones),
                                             service::Writers("trajectory", trajectories, drones)};
  if (!service::WaitMatched(kName, checks, sv::After(args.discovery_timeout_s)))
    return service::StopRequested() ? 0 : 1;

  // The recorder's acknowledgements (StepDone of the tool kind, sender world): ready, then one per step.
  std::unique_ptr<transport::Reader<transport::StepDonePacket>> recorder;
  std::uint64_t recorder_ack = ~std::uint64_t{0};  // newest step acknowledged; ~0 none yet
  bool recorder_ready = false;
  if (opt.recorder) {
    auto dr = t.CreateReader<transport::StepDonePacket>({.topic = service::StepDoneTopic(transport::ProcessKind::kTool),
                                                         .qos = service::DeepReaderQos(transport::QosClass::kClock)});
    if (!dr) return (std::cerr << kName << ": " << dr.error().ToString() << "\n", 1);
    recorder = std::move(dr).value();
    recorder->SetValidator([](const transport::StepDonePacket& p, std::string* why) {
      if (p.vehicle != protocol::kWorldSender || p.header.sender != protocol::kWorldSender ||
          p.process != transport::ProcessKind::kTool)
        return (*why = "not the recorder", false);
      return true;
    });
  }
  const auto take_acks = [&](std::chrono::nanoseconds timeout) {
    auto got = recorder->WaitTake(timeout);
    if (!got) return;
    for (const auto& p : got.value()) {
      if (p.step == service::kReadyStep) {
        recorder_ready = true;
      } else if (p.step != service::kStopAckStep &&
                 (recorder_ack == ~std::uint64_t{0} || p.step > recorder_ack)) {
        recorder_ready = true;
        recorder_ack = p.step;
      }
    }
  };
  if (recorder) {
    if (!service::WaitUntil(sv::After(args.discovery_timeout_s), take_acks, [&] { return recorder_ready; })) {
      if (service::StopRequested()) return 0;
      std::cerr << kName << ": the recorder did not announce ready within " << args.discovery_timeout_s
                << " s; flying without it\n";
      recorder.reset();
    }
  }
  if (recorder) {
    // The recorder matched the world's target writer; the writer must have matched it too, or the
    // first (volatile) targets would not be sent to it.
    std::vector<service::MatchCheck> with_recorder = {service::Readers("target", targets, drones + 1)};
    if (!service::WaitMatched(kName, with_recorder, sv::After(args.discovery_timeout_s)))
      return service::StopRequested() ? 0 : 1;
  }
  const vg::TargetTruth truth(vg::DriveLap(sc.target, sc.seed, 1000 + static_cast<std::uint64_t>(opt.trial)));
  vg::FlightMetrics metrics(sc, *schedules, true);
  const double dt = sc.mpc.dt_s;
  const double duration = opt.duration_s > 0.0 ? std::min(opt.duration_s, sc.target.lap_s) : sc.target.lap_s;
  const auto steps = static_cast<std::uint64_t>(std::floor(duration / dt + 1e-9));
  std::map<std::uint64_t, std::map<VehicleId, protocol::PredictedTrajectoryPacket>> by_step;
  std::vector<std::optional<protocol::PredictedTrajectoryPacket>> latest(drones);
  std::uint64_t seq = 0, late_states = 0, unobserved_steps = 0, stale = 0, current = 0;
  const auto take = [&](std::chrono::nanoseconds timeout) {
    auto got = trajectories.WaitTake(timeout);
    if (!got) return;
    for (auto& p : got.value()) {
      auto& l = latest[p.header.sender];
      if (!l || p.step > l->step) l = p;
      if (p.step >= current) {
        by_step[p.step][p.header.sender] = p;
      } else {
        ++stale;  // a step already accounted for (real time: it came too late)
      }
    }
  };
  heartbeat.SetState(transport::ProcessState::kRunning);
  const auto wall0 = service::Now();
  for (std::uint64_t k = 0; k <= steps; ++k) {
    if (service::StopRequested()) return 0;
    current = k;
    const double tk = static_cast<double>(k) * dt;
    if (args.realtime) service::SleepUntil(wall0 + core::Seconds(tk));
    const vg::TargetState ts = truth.At(tk);
    if (!targets.Write(vg::EncodeTarget(ts, k, k == steps, ++seq)).ok())
      return (std::cerr << kName << ": target write failed at step " << k << "\n", 1);
    std::vector<vg::DroneState> x(drones);
    bool all_known = true;
    if (!args.realtime) {
      const bool all = service::WaitUntil(sv::After(args.lease_s), take,
                                          [&] { return by_step.count(k) != 0 && by_step[k].size() == drones; });
      if (!all) {
        if (service::StopRequested()) return 0;
        for (std::size_t d = 0; d < drones; ++d) {
          if (by_step[k].count(static_cast<VehicleId>(d)) == 0)
            std::cerr << kName << ": drone " << d + 1 << " sent no trajectory for step " << k << " within "
                      << args.lease_s << " s\n";
        }
        return 1;
      }
      for (const auto& [d, p] : by_step[k]) {
        bool solved = false;
        const vg::DroneStepOutput o = vg::DecodeStep(p, &solved);
        x[d] = o.state;
        if (solved && k < steps) metrics.AddSolve(o);
      }
      by_step.erase(k);
    } else {
      // Real time: what has arrived by the next tick (its own step's, or the latest before it).
      take(std::chrono::nanoseconds(0));
      (void)service::WaitUntil(wall0 + core::Seconds(tk + 0.9 * dt), take,
                               [&] { return by_step.count(k) != 0 && by_step[k].size() == drones; });
      for (std::size_t d = 0; d < drones; ++d) {
        const auto it = by_step.count(k) != 0 ? by_step[k].find(static_cast<VehicleId>(d)) : by_step[k].end();
        bool solved = false;
        if (it != by_step[k].end()) {
          const vg::DroneStepOutput o = vg::DecodeStep(it->second, &solved);
          x[d] = o.state;
          if (solved && k < steps) metrics.AddSolve(o);
        } else if (latest[d]) {
          ++late_states;
          x[d] = vg::DecodeStep(*latest[d], &solved).state;
        } else {
          ++late_states;
          all_known = false;
        }
      }
      by_step.erase(k);
    }
    // A drone never heard from yet (real time, a slow start) is nowhere known: its zero state would
    // count as a position (two such drones "meet" at the origin), so the step is not observed.
    if (all_known) {
      metrics.Observe(tk, ts.position, ts.heading_rad, x);
    } else {
      ++unobserved_steps;
    }
    if (recorder && !args.realtime) {
      // Step k is recorded before step k+1 is published (lockstep only: in real time the world
      // does not wait for anyone).
      if (!service::WaitUntil(sv::After(args.lease_s), take_acks,
                              [&] { return recorder_ack != ~std::uint64_t{0} && recorder_ack >= k; })) {
        if (service::StopRequested()) return 0;
        std::cerr << kName << ": the recorder did not acknowledge step " << k << " within " << args.lease_s
                  << " s; dropped, the flight goes on\n";
        recorder.reset();
      }
    }
    heartbeat.SetLastStep(k);
  }
  heartbeat.Stop();
  vg::TrialResult r;
  metrics.Finish(&r);
  r.target = truth.lap();
  r.wall_s = std::chrono::duration<double>(service::Now() - wall0).count();
  const auto finite_or_null = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json j;
  j["scenario"] = sc.name;
  j["mode"] = args.realtime ? "launch-realtime" : "launch";
  j["runs"] = 1;
  j["seed"] = sc.seed;
  j["trial"] = opt.trial;
  j["drones"] = sc.drones;
  j["steps"] = steps;
  j["shots"] = nlohmann::json::array();
  for (const vg::ShotOutcome& o : r.shots) {
    j["shots"].push_back({{"shot", o.shot + 1},
                          {"drone", o.drone + 1},
                          {"start_s", o.start_s},
                          {"psi_error_deg", o.psi_error_deg},
                          {"theta_error_deg", o.theta_error_deg},
                          {"rho_error_m", o.rho_error_m},
                          {"occluded_fraction", o.occluded_fraction}});
  }
  j["min_separation_m"] = finite_or_null(r.min_separation_m);
  j["min_obstacle_clearance_m"] = finite_or_null(r.min_obstacle_clearance_m);
  j["mpc_solve_ms_median"] = Quantile(r.solve_ms, 0.5);
  j["mpc_solve_ms_max"] = Quantile(r.solve_ms, 1.0);
  j["mpc_solve_cpu_ms_median"] = Quantile(r.solve_cpu_ms, 0.5);
  j["mpc_budget_cuts"] = r.budget_cuts;
  j["mpc_budget"] = sc.mpc.max_wall_s > 0.0 ? std::to_string(sc.mpc.max_wall_s) + " s wall"
                                            : std::to_string(sc.mpc.max_iterations) + " iterations";
  j["mpc_solves"] = r.solves;
  j["mpc_failures"] = r.failures;
  j["late_states"] = late_states;
  j["unobserved_steps"] = unobserved_steps;
  j["stale_states"] = stale;
  j["speed_x_realtime"] = duration / std::max(1e-9, r.wall_s);
  const auto rej = trajectories.Total();
  j["trajectories_rejected"] = rej.rejected;
  std::cout << j.dump() << std::endl;
  if (!opt.json.empty()) {
    std::ofstream f(opt.json);
    f << j.dump(2) << "\n";
    if (!f) return (std::cerr << kName << ": cannot write " << opt.json << "\n", 1);
  }
  if (!opt.result.empty()) {
    std::ofstream f(opt.result);
    f << vg::TrialSummaryText(r);
    if (!f) return (std::cerr << kName << ": cannot write " << opt.result << "\n", 1);
  }
  if (!opt.trace.empty()) {
    std::ofstream f(opt.trace);
    f << vg::TraceCsv(r);
    if (!f) return (std::cerr << kName << ": cannot write " << opt.trace << "\n", 1);
  }
  return 0;
}
}  // namespace

int main(int argc, char** argv) { return sv::Main(argc, argv, kName, "world", sv::ConnectedBody(Run)); }
