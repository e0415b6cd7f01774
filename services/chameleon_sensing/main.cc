// swarmtrack-chameleon-sensing --vehicle N --scenario scenarios/chameleon/experimentK.toml
//
// The sensing process of one flying-chameleon vehicle (common/chameleon/vehicle_model.h). It is
// also the vehicle's simulator: the world service models bearing-only UAVs and a single target,
// not the §5 targets nor the chameleon cameras, so this process runs the scenario's target
// trajectories (ground truth) and the vehicle kinematics itself. Per step k:
//   truth(t_k) -> cameras (noise, FOV) -> geolocation -> allocation
//   -> TargetEstimatePacket per target on the shared estimate topic, camera states, vehicle state
//   <- SetpointPacket(step k+1) from swarmtrack-chameleon-control on SetpointTopic(N)
//   -> vehicle kinematics and gimbals advance to t_{k+1}.
// Lockstep with its control process through these messages (no clock service, no sleeps).
// Wire format: swarmtrack/chameleon/wire.h. Exit: 0 done, 1 runtime failure, 2 bad arguments.

#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "swarmtrack/chameleon/vehicle_model.h"
#include "swarmtrack/chameleon/wire.h"
#include "swarmtrack/service/chameleon_args.h"
#include "swarmtrack/service/heartbeat.h"
#include "swarmtrack/service/service.h"

using namespace swarmtrack;  // NOLINT
namespace ch = swarmtrack::chameleon;
using protocol::TargetEstimatePacket;
using protocol::ObservationPacket;
using protocol::VehicleStatePacket;
using transport::SetpointPacket;

namespace {

constexpr const char* kName = "swarmtrack-chameleon-sensing";

struct Options : service::ChameleonOptions {
  long long seed = -1;
  int consumers = 1;
};

std::string Fmt(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

int Run(const service::ServiceArgs& args, const Options& opt, ch::ChameleonScenario& sc, transport::Transport& t) {
  ch::VehicleConfig& cfg = sc.vehicle;
  const VehicleId id = cfg.vehicle;
  const std::size_t nt = sc.targets.size();
  service::Endpoints endpoints(t);
  auto ew = endpoints.Writer<TargetEstimatePacket>(
      {.topic = std::string(ch::kSharedEstimateTopic), .qos = service::SharedEstimateQos()});
  std::vector<std::unique_ptr<transport::Writer<ObservationPacket>>> cam_w;
  for (std::size_t i = 0; i < cfg.tracking.size(); ++i)
    cam_w.push_back(endpoints.Writer<ObservationPacket>({.topic = ch::CameraTopic(id, i), .qos = std::nullopt}));
  auto state_w =
      endpoints.Writer<VehicleStatePacket>({.topic = std::string(ch::kVehicleStateTopic), .qos = std::nullopt});
  auto sp_r = endpoints.Reader<SetpointPacket>({.topic = ch::SetpointTopic(id), .qos = service::LockstepDataQos()});
  if (!endpoints.ok()) return (std::cerr << kName << ": " << endpoints.error() << "\n", 1);
  auto& estimates_w = *ew;
  auto& setpoints = *sp_r;
  setpoints.SetValidator([id](const SetpointPacket& p, std::string* why) {
    if (p.vehicle != id) return (*why = "setpoint for another vehicle", false);
    if (!p.position.allFinite() || p.position.cwiseAbs().maxCoeff() > 1e6)
      return (*why = "setpoint position not finite or out of range", false);
    return true;
  });

  // About 1 Hz from here on, as every process of the swarm (after the endpoints: it reads them).
  service::Heartbeat heartbeat(t, {id, transport::ProcessKind::kSensing});
  heartbeat.Count(estimates_w);
  for (const auto& w : cam_w) heartbeat.Count(*w);
  heartbeat.Count(*state_w);
  heartbeat.Count(setpoints);
  if (!heartbeat.ok()) std::cerr << kName << ": vehicle " << id << ": no heartbeats: " << heartbeat.error() << "\n";
  heartbeat.Start();

  std::vector<service::MatchCheck> checks;
  checks.push_back(service::Readers("target_estimate", estimates_w, static_cast<std::size_t>(opt.consumers)));
  checks.push_back(service::Writers("setpoint", setpoints, 1));
  const auto discovery = service::Now() + core::Seconds(args.discovery_timeout_s);
  if (!service::WaitMatched(kName, checks, discovery)) return service::StopRequested() ? 0 : 1;

  heartbeat.SetState(transport::ProcessState::kRunning);

  std::ofstream csv;
  if (!opt.out.empty()) {
    csv.open(opt.out);
    if (!csv) return (std::cerr << kName << ": cannot write " << opt.out << "\n", 1);
    csv << "step,x,y,z,geolocated,tracking,max_geolocation_error_m,mean_j_true,max_j_true\n";
  }
  ch::SensingState s = ch::InitialSensingState(cfg, nt);
  std::uint64_t seq = 0, stale = 0, cam_seq = 0;
  double worst_err = 0.0;
  for (int k = 0; k < sc.steps; ++k) {
    if (service::StopRequested()) return 0;
    const auto step = static_cast<std::uint64_t>(k);
    const std::vector<Vec3> truth = sc.TruthAt(k);
    const Vec3 position = s.pose.position_w;
    const auto est = ch::SensingStep(cfg, truth, &s);
    for (std::size_t j = 0; j < nt; ++j) {
      if (!estimates_w.Write(ch::EncodeEstimate(id, static_cast<std::uint32_t>(j), step, cfg.dt_s, est[j], ++seq)).ok())
        return (std::cerr << kName << ": write failed at step " << k << "\n", 1);
    }
    // The metrics on the true targets only go to --out: without it the error is all that is used.
    const ch::SensingOutcome outcome =
        csv.is_open() ? ch::EvaluateSensing(cfg, truth, position, est) : ch::ScoreEstimates(truth, est);
    worst_err = std::max(worst_err, outcome.max_geolocation_error_m);
    for (std::size_t i = 0; i < cam_w.size(); ++i) {
      ObservationPacket o;
      o.header = {id, ++cam_seq, static_cast<std::int64_t>(std::llround(k * cfg.dt_s * 1e9))};
      o.step = step;
      const int j = s.gimbals[i].target;
      o.target_visible = j >= 0 && est[static_cast<std::size_t>(j)].source == ch::EstimateSource::kTracking &&
                         est[static_cast<std::size_t>(j)].camera == static_cast<int>(i);
      // A gimballed camera: its joints, no bearing or heading measurement (ObservationPacket).
      o.gimbal_yaw_rad = s.gimbals[i].joints.yaw;
      o.gimbal_roll_rad = s.gimbals[i].joints.roll;
      o.gimbal_pitch_rad = s.gimbals[i].joints.pitch;
      o.gps_position = ch::TrackingCameraPosition(cfg, s, i);
      (void)cam_w[i]->Write(o);  // best-effort state: a lost sample is fine
    }
    VehicleStatePacket vs;
    vs.header = {id, step + 1, static_cast<std::int64_t>(std::llround(k * cfg.dt_s * 1e9))};
    vs.step = step;
    vs.position = position;
    vs.velocity = s.velocity;
    vs.yaw_rad = 0.0;
    vs.mode = protocol::FlightMode::kTrack;
    (void)state_w->Write(vs);
    if (csv.is_open()) {
      csv << k << "," << Fmt(position.x()) << "," << Fmt(position.y()) << "," << Fmt(position.z()) << ","
          << outcome.geolocated << "," << outcome.tracking << "," << Fmt(outcome.max_geolocation_error_m) << ","
          << Fmt(outcome.truth_metrics.mean_j) << "," << Fmt(outcome.truth_metrics.max_j) << "\n";
    }
    // Wait for the setpoint of step k+1 (older ones are stale duplicates: counted, ignored).
    Vec3 setpoint = Vec3::Constant(kNaN);
    bool have = false;
    const auto deadline = service::Now() + core::Seconds(opt.step_timeout_s);
    service::WaitUntil(
        deadline,
        [&](std::chrono::nanoseconds timeout) {
          auto got = setpoints.WaitTake(timeout);
          if (!got) return;
          for (const auto& p : got.value()) {
            if (p.step == step + 1) {
              setpoint = p.position;
              have = true;
            } else {
              ++stale;
            }
          }
        },
        [&] { return have; });
    if (!have) {
      if (service::StopRequested()) return 0;
      std::cerr << kName << ": no setpoint for step " << k + 1 << " within " << opt.step_timeout_s << " s\n";
      return 1;
    }
    ch::AdvanceVehicle(cfg, setpoint, &s);
    heartbeat.SetLastStep(step);
  }
  heartbeat.Stop();
  const auto tot = setpoints.Total();
  // The launcher parses this line (nlohmann writes NaN as null).
  const nlohmann::json summary{{"process", kName},
                               {"vehicle", id},
                               {"steps", sc.steps},
                               {"max_geolocation_error_m", worst_err},
                               {"setpoints_received", tot.received},
                               {"setpoints_rejected", tot.rejected},
                               {"setpoints_stale", stale}};
  std::cout << summary.dump() << "\n";
  if (tot.rejected > 0) std::cerr << kName << ": last rejection: " << setpoints.LastRejection() << "\n";
  return service::BoundTeardown(kName, 0);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    service::ServiceArgs args;
    Options opt;
    ch::ChameleonScenario sc;
    const auto rc = service::ParseChameleonService(
        argc, argv, kName, "chameleon_sensing", "pose, geolocation error, true metrics", &args, &opt, &sc,
        [&opt](CLI::App* a) {
          a->add_option("--seed", opt.seed, "run seed (default: the scenario's [chameleon] seed)");
          a->add_option("--consumers", opt.consumers,
                        "readers of this vehicle's estimates to wait for before the first step: its control process "
                        "plus every chameleon that lists it in --peers (they pace each other through the estimates; "
                        "a sample written before a reader matched may never reach it)")
              ->check(CLI::Range(1, 1024));
        });
    if (rc) return *rc;
    if (opt.seed < -1) return (std::cerr << kName << ": --seed: expected >= 0\n", 2);
    if (opt.seed >= 0) sc.vehicle.seed = static_cast<std::uint64_t>(opt.seed);
    service::InstallStopHandler();
    auto t = service::MakeTransport(kName, args);
    if (!t) return 1;
    return Run(args, opt, sc, *t);
  } catch (const std::exception& e) {
    std::cerr << kName << ": " << e.what() << "\n";
    return 1;
  }
}
