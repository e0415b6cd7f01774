// swarmtrack-chameleon-control --vehicle N --scenario scenarios/chameleon/experimentK.toml
//   [--strategy naive-uniform|naive-hull|analytic|opt-uniform|opt-minmax] [--peers "1,2"]
//
// The positioning process of one flying-chameleon vehicle (§4). Per step k (simulation time
// t_k = k T_m) it reads target estimates on the shared topic (swarmtrack/chameleon/wire.h): its own
// vehicle's packets for step k (one per target, valid or not: the step is complete when all have
// arrived) and, for every peer of --peers (other chameleons, bearing-only UAVs), the newest
// estimate of each shared target stamped <= t_k, predicted to t_k with its velocity, once that
// peer has reached t_k (an estimate stamped >= t_k arrived). It fuses them per target (information
// form), solves the positioning problem with the strategy, warm-started from the previous
// setpoint, and publishes SetpointPacket(step k+1) on SetpointTopic(N). A peer that has not
// reached t_k within --peer-lease seconds is dropped (reported) until it catches up, so a dead
// peer does not stall the vehicle (chameleon::PeerLeases, unit tested with a fake clock). With live
// peers the run is deterministic for a seed.
// Exit: 0 done, 1 runtime failure, 2 bad arguments.

#include <algorithm>
#include <cmath>
#include <map>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "swarmtrack/chameleon/peer_leases.h"
#include "swarmtrack/chameleon/vehicle_model.h"
#include "swarmtrack/chameleon/wire.h"
#include "swarmtrack/service/chameleon_args.h"
#include "swarmtrack/service/heartbeat.h"
#include "swarmtrack/service/service.h"

using namespace swarmtrack;  // NOLINT
namespace ch = swarmtrack::chameleon;
using protocol::TargetEstimatePacket;
using transport::SetpointPacket;

namespace {

constexpr const char* kName = "swarmtrack-chameleon-control";
constexpr std::size_t kMaxPending = 4096;  ///< early packets kept per target topic

struct Options : service::ChameleonOptions {
  std::string strategy;
  std::string peers;
  double peer_lease_s = 2.0;
};

std::string Fmt(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

using ch::PeerTargets;

/// "V" (every target of the scenario) or "V:j+j+..." (only those ids), comma-separated, e.g.
/// "1,2" (two chameleons flying the same scenario) or "0:0" (a bearing-only UAV: world target 0).
bool ParsePeers(const std::string& text, VehicleId self, std::size_t targets, PeerTargets* peers, std::string* why) {
  auto number = [](const std::string& item, long max, long* out) {
    char* end = nullptr;
    *out = std::strtol(item.c_str(), &end, 10);
    return !item.empty() && end != item.c_str() && *end == '\0' && *out >= 0 && *out <= max;
  };
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const auto colon = item.find(':');
    long v = 0;
    if (!number(item.substr(0, colon), 0xFFFF, &v)) return (*why = "'" + item + "': '" + item.substr(0, colon) + "' is not a vehicle id", false);
    if (static_cast<VehicleId>(v) == self) return (*why = "lists the own vehicle", false);
    if (peers->count(static_cast<VehicleId>(v))) return (*why = "vehicle " + std::to_string(v) + " listed twice", false);
    std::vector<std::uint32_t> ids;
    if (colon == std::string::npos) {
      for (std::size_t j = 0; j < targets; ++j) ids.push_back(static_cast<std::uint32_t>(j));
    } else {
      std::stringstream ts(item.substr(colon + 1));
      std::string t;
      while (std::getline(ts, t, '+')) {
        long j = 0;
        if (!number(t, static_cast<long>(targets) - 1, &j))
          return (*why = "'" + item + "': target '" + t + "' is not in 0.." + std::to_string(targets - 1), false);
        ids.push_back(static_cast<std::uint32_t>(j));
      }
      if (ids.empty()) return (*why = "'" + item + "': no target after ':'", false);
    }
    (*peers)[static_cast<VehicleId>(v)] = ids;
  }
  return true;
}

int Run(const service::ServiceArgs& args, const Options& opt, const ch::ChameleonScenario& sc, const PeerTargets& peers,
        transport::Transport& t) {
  const ch::VehicleConfig& cfg = sc.vehicle;
  const VehicleId id = cfg.vehicle;
  const std::size_t nt = sc.targets.size();
  // Reader-local depth well above the class depth: a bearing-only peer publishes every 0.05 s,
  // and the estimate stamped <= t_k must still be in the history when this process drains it.
  transport::Qos qos = service::SharedEstimateQos();
  qos.depth = 512;
  auto rr = t.CreateReader<TargetEstimatePacket>({.topic = std::string(ch::kSharedEstimateTopic), .qos = qos});
  if (!rr) return (std::cerr << kName << ": " << rr.error().ToString() << "\n", 1);
  auto& reader = *rr.value();
  // Malformed packets are rejected (counted per sender by the transport). Well-formed ones from
  // vehicles that are not peers, or of targets a peer does not share with us, are ignored in
  // absorb(): the shared topic carries every vehicle's estimates, most of them for someone else.
  reader.SetValidator([id, nt](const TargetEstimatePacket& p, std::string* why) {
    if (!protocol::IsValid(p, why)) return false;
    if (p.header.sender == id && p.target >= nt)
      return (*why = "own estimate of target " + std::to_string(p.target) + ": not in the scenario", false);
    if (p.valid) {
      if (auto rep = ch::DecodeEstimate(p); !rep) return (*why = rep.error().message, false);
    }
    return true;
  });
  auto sw = t.CreateWriter<SetpointPacket>({.topic = ch::SetpointTopic(id), .qos = service::LockstepDataQos()});
  if (!sw) return (std::cerr << kName << ": " << sw.error().ToString() << "\n", 1);
  auto& setpoints = *sw.value();

  // About 1 Hz from here on, as every process of the swarm (after the endpoints: it reads them).
  service::Heartbeat heartbeat(t, {id, transport::ProcessKind::kControl});
  heartbeat.Count(reader);
  heartbeat.Count(setpoints);
  if (!heartbeat.ok()) std::cerr << kName << ": vehicle " << id << ": no heartbeats: " << heartbeat.error() << "\n";
  heartbeat.Start();

  const std::vector<service::MatchCheck> checks{service::Writers("target_estimate", reader, 1 + peers.size()),
                                                service::Readers("setpoint", setpoints, 1)};
  const auto discovery = service::Now() + core::Seconds(args.discovery_timeout_s);
  if (!service::WaitMatched(kName, checks, discovery)) return service::StopRequested() ? 0 : 1;

  heartbeat.SetState(transport::ProcessState::kRunning);

  std::ofstream csv;
  if (!opt.out.empty()) {
    csv.open(opt.out);
    if (!csv) return (std::cerr << kName << ": cannot write " << opt.out << "\n", 1);
    csv << "step,sx,sy,sz,index,targets_used,peer_reports,status\n";
  }
  ch::ControlState state;
  std::uint64_t seq = 0, stale = 0, peer_used = 0, failures = 0, ignored = 0;
  ch::PeerLeases leases(peers, core::Seconds(opt.peer_lease_s));
  core::Clock& clock = core::SteadyClock::Instance();
  ch::PeerReports peer_reports;
  std::vector<TargetEstimatePacket> pending;  // own packets of a later step (bounded)
  for (int k = 0; k < sc.steps; ++k) {
    if (service::StopRequested()) return 0;
    const auto step = static_cast<std::uint64_t>(k);
    const auto t_k = static_cast<std::int64_t>(std::llround(static_cast<double>(k) * cfg.dt_s * 1e9));
    std::vector<bool> own(nt, false);
    std::vector<ch::TargetReport> reports;
    auto absorb = [&](const TargetEstimatePacket& p) {
      if (p.header.sender != id) {
        const auto peer = peers.find(p.header.sender);
        if (peer == peers.end() || std::find(peer->second.begin(), peer->second.end(), p.target) == peer->second.end()) {
          ++ignored;
          return;
        }
        auto decoded = p.valid ? ch::DecodeEstimate(p) : core::Result<ch::TargetReport>(ch::TargetReport{});
        ch::TargetReport r = decoded.ok() ? decoded.value() : ch::TargetReport{};
        if (!p.valid || !decoded.ok()) {  // "no estimate at this time"
          r = ch::TargetReport{};
          r.source = p.header.sender;
          r.target = p.target;
          r.step = p.step;
          r.stamp_ns = p.header.stamp_ns;
        }
        peer_reports.Add(r);
        return;
      }
      if (p.step < step) {
        ++stale;
        return;
      }
      if (p.step > step) {
        if (pending.size() < kMaxPending) pending.push_back(p); else ++stale;
        return;
      }
      if (own[p.target]) ++stale;  // duplicate
      own[p.target] = true;
      if (p.valid) {
        if (auto r = ch::DecodeEstimate(p)) reports.push_back(r.value());
      }
    };
    {
      std::vector<TargetEstimatePacket> early;
      early.swap(pending);
      for (const auto& p : early) absorb(p);
    }
    auto own_complete = [&] { return std::all_of(own.begin(), own.end(), [](bool b) { return b; }); };
    auto complete = [&] { return own_complete() && leases.Complete(peer_reports, t_k); };
    auto poll = [&](std::chrono::nanoseconds timeout) {
      auto got = reader.WaitTake(timeout);
      if (got) {
        for (const auto& p : got.value()) absorb(p);
      }
    };
    const auto deadline = clock.Now() + core::Seconds(opt.step_timeout_s);
    service::WaitUntil(deadline, poll, own_complete);
    if (!own_complete()) {
      if (service::StopRequested()) return 0;
      std::cerr << kName << ": estimates of step " << k << " incomplete after " << opt.step_timeout_s << " s\n";
      return 1;
    }
    // Peers: dropped ones rejoin once they caught up; live ones get the lease to reach t_k.
    for (VehicleId v : leases.Rejoin(peer_reports, t_k))
      std::cerr << kName << ": step " << k << ": peer " << v << " is back\n";
    leases.BeginLease(clock.Now());
    service::WaitUntil(leases.lease_deadline(), poll, complete);
    if (service::StopRequested()) return 0;
    for (VehicleId v : leases.Expire(peer_reports, t_k)) {
      std::cerr << kName << ": step " << k << ": peer " << v
                << " has not reached t = " << Fmt(static_cast<double>(t_k) * 1e-9) << " s within " << opt.peer_lease_s
                << " s: dropped until it catches up\n";
    }
    std::size_t from_peers = 0;
    for (const auto& [v, ids] : peers) {
      if (leases.Dropped(v)) continue;
      for (auto j : ids) {
        const auto r = peer_reports.At(v, j, t_k);
        if (r && r->position.allFinite()) {
          reports.push_back(*r);
          ++from_peers;
        }
      }
    }
    peer_used += from_peers;
    const ch::ControlOutput co = ch::ControlStep(cfg, nt, reports, &state);
    if (co.result.status != ch::ErrorCode::kOk) ++failures;
    SetpointPacket sp;
    sp.header = {id, ++seq, static_cast<std::int64_t>(std::llround((k + 1) * cfg.dt_s * 1e9))};
    sp.vehicle = id;
    sp.step = step + 1;
    sp.position = co.setpoint;
    if (!setpoints.Write(sp).ok()) return (std::cerr << kName << ": setpoint write failed at step " << k << "\n", 1);
    if (csv) {
      csv << k << "," << Fmt(co.setpoint.x()) << "," << Fmt(co.setpoint.y()) << "," << Fmt(co.setpoint.z()) << ","
          << Fmt(co.result.index) << "," << co.targets_used.size() << "," << from_peers << ","
          << ch::StatusName(co.result.status) << "\n";
    }
    heartbeat.SetLastStep(step);
  }
  heartbeat.SetState(transport::ProcessState::kStopping);
  // Linger until the sensing process has left (it exits once it has the last setpoint), bounded.
  const auto linger = service::Now() + std::chrono::seconds(5);
  service::WaitUntil(
      linger, [&](std::chrono::nanoseconds timeout) { (void)reader.Wait(timeout); },
      [&] {
        auto m = setpoints.MatchedReaders();
        return !m.ok() || m.value() == 0;
      });
  heartbeat.Stop();
  const transport::LinkCounters tot = reader.Total();
  // The launcher parses this line.
  const nlohmann::json summary{{"process", kName},
                               {"vehicle", id},
                               {"strategy", ch::StrategyName(cfg.strategy)},
                               {"steps", sc.steps},
                               {"estimates_received", tot.received},
                               {"estimates_rejected", tot.rejected},
                               {"estimates_ignored", ignored},
                               {"stale", stale},
                               {"peer_estimates_used", peer_used},
                               {"peer_drops", leases.drops()},
                               {"solver_failures", failures}};
  std::cout << summary.dump() << "\n";
  if (tot.rejected > 0) std::cerr << kName << ": last rejection: " << reader.LastRejection() << "\n";
  return service::BoundTeardown(kName, 0);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    service::ServiceArgs args;
    Options opt;
    ch::ChameleonScenario sc;
    const auto rc = service::ParseChameleonService(
        argc, argv, kName, "chameleon_control", "setpoint, index", &args, &opt, &sc, [&opt](CLI::App* a) {
          a->add_option("--strategy", opt.strategy, "positioning strategy (default: the scenario's [chameleon] strategy)");
          a->add_option("--peers", opt.peers,
                        "vehicles whose estimates to fuse: \"V\" (every target) or \"V:j+j\" (those target ids), "
                        "comma-separated, e.g. \"1,2\" or \"0:0\"");
          a->add_option("--peer-lease", opt.peer_lease_s, "seconds a peer may lag behind before it is dropped")
              ->check(CLI::Range(0.01, 600.0));
        });
    if (rc) return *rc;
    if (!opt.strategy.empty() && !ch::ParseStrategy(opt.strategy, &sc.vehicle.strategy))
      return (std::cerr << kName << ": --strategy: expected naive-uniform, naive-hull, analytic, opt-uniform or "
                                    "opt-minmax, got '" << opt.strategy << "'\n", 2);
    std::string why;
    PeerTargets peers;
    if (!ParsePeers(opt.peers, sc.vehicle.vehicle, sc.targets.size(), &peers, &why))
      return (std::cerr << kName << ": --peers: " << why << "\n", 2);
    service::InstallStopHandler();
    auto t = service::MakeTransport(kName, args);
    if (!t) return 1;
    return Run(args, opt, sc, peers, *t);
  } catch (const std::exception& e) {
    std::cerr << kName << ": " << e.what() << "\n";
    return 1;
  }
}
