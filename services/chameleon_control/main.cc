// swarmtrack-chameleon-control --vehicle N --scenario scenarios/chameleon/experimentK.toml
//   [--strategy naive-uniform|naive-hull|analytic|opt-uniform|opt-minmax] [--peers "1,2"]
//
// The positioning process of one flying-chameleon vehicle (§4). Per step k it reads the target
// estimates of every target index j on EstimateTopic(j) (swarmtrack/chameleon/wire.h): its own
// vehicle's packets for step k (one per target, valid or not: the step is complete when all
// have arrived) and, if --peers lists other vehicles (chameleons or bearing-only UAVs publishing
// in the same format), their packets for the same step that have arrived by then; fuses them per
// target (inverse variance), solves the positioning problem with the strategy, warm-started from
// the previous setpoint, and publishes SetpointPacket(step k+1) on SetpointTopic(N).
// Own-vehicle runs are deterministic; peer estimates are used as they arrive (timing dependent).
// Exit: 0 done, 1 runtime failure, 2 bad arguments.

#include <cmath>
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

#include "swarmtrack/chameleon/vehicle_model.h"
#include "swarmtrack/chameleon/wire.h"
#include "swarmtrack/service/chameleon_args.h"
#include "swarmtrack/service/service.h"

using namespace swarmtrack;  // NOLINT
namespace ch = swarmtrack::chameleon;
using protocol::TargetEstimatePacket;
using transport::SetpointPacket;

namespace {

constexpr const char* kName = "swarmtrack-chameleon-control";
constexpr std::size_t kMaxPending = 4096;  ///< early packets kept per target topic

struct Options {
  int steps = -1;
  std::string strategy;
  std::string peers;
  double step_timeout_s = 20.0;
  std::string out;
};

std::string Fmt(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

bool ParsePeers(const std::string& text, VehicleId self, std::set<VehicleId>* peers, std::string* why) {
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    char* end = nullptr;
    const long v = std::strtol(item.c_str(), &end, 10);
    if (end == item.c_str() || *end != '\0' || v < 0 || v > 0xFFFF) return (*why = "'" + item + "' is not a vehicle id", false);
    if (static_cast<VehicleId>(v) == self) return (*why = "lists the own vehicle", false);
    peers->insert(static_cast<VehicleId>(v));
  }
  return true;
}

int Run(const service::ServiceArgs& args, const Options& opt, const ch::ChameleonScenario& sc,
        const std::set<VehicleId>& peers, transport::Transport& t) {
  const ch::VehicleConfig& cfg = sc.vehicle;
  const VehicleId id = cfg.vehicle;
  const std::size_t nt = sc.targets.size();
  std::vector<std::unique_ptr<transport::Reader<TargetEstimatePacket>>> readers;
  for (std::size_t j = 0; j < nt; ++j) {
    auto r = t.CreateReader<TargetEstimatePacket>(
        {.topic = ch::EstimateTopic(static_cast<std::uint32_t>(j)), .qos = service::LockstepDataQos()});
    if (!r) return (std::cerr << kName << ": " << r.error().ToString() << "\n", 1);
    const auto target = static_cast<std::uint32_t>(j);
    r.value()->SetValidator([id, &peers, target](const TargetEstimatePacket& p, std::string* why) {
      if (!protocol::IsValid(p, why)) return false;
      if (p.header.sender != id && peers.count(p.header.sender) == 0) return (*why = "sender not in --peers", false);
      ch::TargetReport rep;
      if (p.valid && !ch::DecodeEstimate(p, target, &rep, why)) return false;
      return true;
    });
    readers.push_back(std::move(r).value());
  }
  auto sw = t.CreateWriter<SetpointPacket>({.topic = ch::SetpointTopic(id), .qos = service::LockstepDataQos()});
  if (!sw) return (std::cerr << kName << ": " << sw.error().ToString() << "\n", 1);
  auto& setpoints = *sw.value();

  std::vector<service::MatchCheck> checks;
  for (std::size_t j = 0; j < nt; ++j)
    checks.push_back(service::Writers("target_estimate/t" + std::to_string(j), *readers[j], 1 + peers.size()));
  checks.push_back(service::Readers("setpoint", setpoints, 1));
  const auto discovery = service::Clock::now() + std::chrono::duration_cast<service::Clock::duration>(
                                                     std::chrono::duration<double>(args.discovery_timeout_s));
  if (!service::WaitMatched(kName, checks, discovery)) return service::StopRequested() ? 0 : 1;

  std::ofstream csv;
  if (!opt.out.empty()) {
    csv.open(opt.out);
    if (!csv) return (std::cerr << kName << ": cannot write " << opt.out << "\n", 1);
    csv << "step,sx,sy,sz,index,targets_used,status\n";
  }
  ch::ControlState state;
  std::uint64_t seq = 0, stale = 0, peer_used = 0, failures = 0;
  // Packets per target that arrived early (a later step), kept for their step.
  std::vector<std::vector<TargetEstimatePacket>> pending(nt);
  for (int k = 0; k < sc.steps; ++k) {
    if (service::StopRequested()) return 0;
    const auto step = static_cast<std::uint64_t>(k);
    std::vector<bool> own(nt, false);
    std::vector<ch::TargetReport> reports;
    auto absorb = [&](std::size_t j, const TargetEstimatePacket& p) {
      if (p.step < step) {
        ++stale;
        return;
      }
      if (p.step > step) {  // a peer ahead of us: keep for its step (bounded)
        if (pending[j].size() < kMaxPending) pending[j].push_back(p); else ++stale;
        return;
      }
      if (p.header.sender == id) {
        if (own[j]) ++stale;  // duplicate
        own[j] = true;
      } else {
        ++peer_used;
      }
      ch::TargetReport r;
      if (p.valid && ch::DecodeEstimate(p, static_cast<std::uint32_t>(j), &r, nullptr)) reports.push_back(r);
    };
    for (std::size_t j = 0; j < nt; ++j) {
      std::vector<TargetEstimatePacket> early;
      early.swap(pending[j]);
      for (const auto& p : early) absorb(j, p);
    }
    auto complete = [&] {
      for (bool b : own)
        if (!b) return false;
      return true;
    };
    const auto deadline = service::Clock::now() + std::chrono::duration_cast<service::Clock::duration>(
                                                      std::chrono::duration<double>(opt.step_timeout_s));
    service::WaitUntil(
        deadline,
        [&](std::chrono::nanoseconds timeout) {
          // Block on the first target still missing; drain the others without blocking.
          std::size_t first = nt;
          for (std::size_t j = 0; j < nt; ++j)
            if (!own[j]) { first = j; break; }
          for (std::size_t j = 0; j < nt; ++j) {
            auto got = j == first ? readers[j]->WaitTake(timeout) : readers[j]->Take();
            if (!got) continue;
            for (const auto& p : got.value()) absorb(j, p);
          }
        },
        complete);
    if (!complete()) {
      if (service::StopRequested()) return 0;
      std::cerr << kName << ": estimates of step " << k << " incomplete after " << opt.step_timeout_s << " s\n";
      return 1;
    }
    const ch::ControlOutput co = ch::ControlStep(cfg, nt, reports, &state);
    if (co.result.status != ch::Status::kOk) ++failures;
    SetpointPacket sp;
    sp.header = {id, ++seq, static_cast<std::int64_t>(std::llround((k + 1) * cfg.dt_s * 1e9))};
    sp.vehicle = id;
    sp.step = step + 1;
    sp.position = co.setpoint;
    if (!setpoints.Write(sp).ok()) return (std::cerr << kName << ": setpoint write failed at step " << k << "\n", 1);
    if (csv) {
      csv << k << "," << Fmt(co.setpoint.x()) << "," << Fmt(co.setpoint.y()) << "," << Fmt(co.setpoint.z()) << ","
          << Fmt(co.result.index) << "," << co.targets_used.size() << "," << ch::StatusName(co.result.status) << "\n";
    }
  }
  // Linger until the sensing process has left (it exits once it has the last setpoint), bounded.
  const auto linger = service::Clock::now() + std::chrono::seconds(5);
  service::WaitUntil(
      linger, [&](std::chrono::nanoseconds timeout) { (void)readers[0]->Wait(timeout); },
      [&] {
        auto m = setpoints.MatchedReaders();
        return !m.ok() || m.value() == 0;
      });
  transport::LinkCounters tot;
  for (const auto& r : readers) {
    const auto c = r->Total();
    tot.received += c.received;
    tot.accepted += c.accepted;
    tot.rejected += c.rejected;
  }
  std::cout << "{\"process\": \"" << kName << "\", \"vehicle\": " << id << ", \"strategy\": \""
            << ch::StrategyName(cfg.strategy) << "\", \"steps\": " << sc.steps << ", \"estimates_received\": " << tot.received
            << ", \"estimates_rejected\": " << tot.rejected << ", \"stale\": " << stale << ", \"peer_estimates_used\": "
            << peer_used << ", \"solver_failures\": " << failures << "}\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    service::ServiceArgs args;
    Options opt;
    const int rc = service::ParseArgs(argc, argv, kName, true, &args, [&opt](void* app) {
      auto* a = static_cast<CLI::App*>(app);
      a->add_option("--steps", opt.steps, "number of steps (default: the scenario's)");
      a->add_option("--strategy", opt.strategy, "positioning strategy (default: the scenario's [chameleon] strategy)");
      a->add_option("--peers", opt.peers, "other vehicles whose estimates to fuse, e.g. \"1,2\"");
      a->add_option("--step-timeout", opt.step_timeout_s, "seconds to wait for a step's estimates before failing");
      a->add_option("--out", opt.out, "per-step CSV (default with --run-dir: RUN_DIR/chameleon_control_vN.csv; setpoint, index)");
    });
    if (rc >= 0) return rc == 0 ? 0 : 2;  // CLI11 parse errors have their own codes: bad arguments = 2
    ch::ChameleonScenario sc;
    if (const int bad = service::LoadChameleonService(kName, args, opt.step_timeout_s, opt.steps, &sc); bad >= 0) {
      return bad;
    }
    if (!opt.strategy.empty() && !ch::ParseStrategy(opt.strategy, &sc.vehicle.strategy))
      return (std::cerr << kName << ": --strategy: expected naive-uniform, naive-hull, analytic, opt-uniform or "
                                    "opt-minmax, got '" << opt.strategy << "'\n", 2);
    std::string why;
    std::set<VehicleId> peers;
    if (!ParsePeers(opt.peers, sc.vehicle.vehicle, &peers, &why))
      return (std::cerr << kName << ": --peers: " << why << "\n", 2);
    if (opt.out.empty() && !args.run_dir.empty())
      opt.out = args.run_dir + "/chameleon_control_v" + std::to_string(args.vehicle) + ".csv";
    service::InstallStopHandler();
    auto t = service::MakeTransport(kName, args);
    if (!t) return 1;
    return Run(args, opt, sc, peers, *t);
  } catch (const std::exception& e) {
    std::cerr << kName << ": " << e.what() << "\n";
    return 1;
  }
}
