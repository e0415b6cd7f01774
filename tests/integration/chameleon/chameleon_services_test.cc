// swarmtrack-chameleon-sensing + swarmtrack-chameleon-control as two processes on one DDS domain
// (shared memory off: the transport's default) run §5 Experiment 1 for 200 steps and give the same
// per-step numbers as chameleon::RunInProcess with the same seed and strategy (within 1e-9; in
// practice bit-identical: doubles cross the wire unchanged and both sides call the same
// functions in the same order). Synchronisation is by messages only (lockstep handshake).

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "swarmtrack/chameleon/vehicle_model.h"
#include "swarmtrack/chameleon/wire.h"
#include "swarmtrack/service/service.h"
#include "swarmtrack/test_support/support.h"
#include "swarmtrack/transport/transport.h"

namespace swarmtrack::chameleon {
namespace {

using test::Env;
using test::ReadCsv;
using test::Spawn;
using test::WaitExit;
using test::ReadFile;

std::string Scenario() { return test::SourceDir() + "/scenarios/chameleon/experiment1.toml"; }

std::vector<std::string> Common(const std::string& dds, int domain) {
  return {"--vehicle", "0", "--scenario", Scenario(), "--dds", dds, "--domain", std::to_string(domain),
          "--discovery-timeout", "20", "--step-timeout", "20"};
}

/// "mixed": sensing on Fast DDS, control on Cyclone DDS (the estimates and setpoints cross vendors).
std::string SensingVendor(const std::string& dds) { return dds == "mixed" ? "fastdds" : dds; }
std::string ControlVendor(const std::string& dds) { return dds == "mixed" ? "cyclonedds" : dds; }

struct RunResult {
  std::string dir, control_log, sensing_log;
};

/// Runs both processes; `before_sensing` runs after the control process started (e.g. injection).
void RunPair(const std::string& dds, int domain, const std::string& strategy, RunResult* out,
             const std::function<void()>& before_sensing = {}, const std::vector<std::string>& control_extra = {}) {
  const std::string bin = Env("SWARMTRACK_BIN_DIR");
  ASSERT_FALSE(bin.empty());
  out->dir = test::MakeTempDir("chameleon-" + dds);
  ASSERT_FALSE(out->dir.empty());
  out->control_log = out->dir + "/control.log";
  out->sensing_log = out->dir + "/sensing.log";
  std::vector<std::string> c{bin + "/swarmtrack-chameleon-control"};
  for (auto& a : Common(ControlVendor(dds), domain)) c.push_back(a);
  for (auto a : {std::string("--strategy"), strategy, std::string("--out"), out->dir + "/control.csv"}) c.push_back(a);
  for (const auto& a : control_extra) c.push_back(a);
  std::vector<std::string> s{bin + "/swarmtrack-chameleon-sensing"};
  for (auto& a : Common(SensingVendor(dds), domain)) s.push_back(a);
  s.push_back("--out");
  s.push_back(out->dir + "/sensing.csv");
  const pid_t pc = Spawn(c, out->control_log);
  ASSERT_GT(pc, 0);
  if (before_sensing) before_sensing();
  const pid_t ps = Spawn(s, out->sensing_log);
  ASSERT_GT(ps, 0);
  EXPECT_EQ(WaitExit(ps), 0) << ReadFile(out->sensing_log);
  EXPECT_EQ(WaitExit(pc), 0) << ReadFile(out->control_log);
}

void CheckAgainstInProcess(const RunResult& r, Strategy strategy) {
  auto loaded = LoadChameleonScenario(Scenario());
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  ChameleonScenario sc = std::move(loaded).value();
  sc.vehicle.strategy = strategy;
  const auto ref = RunInProcess(sc, sc.steps);
  const auto ctrl = ReadCsv(r.dir + "/control.csv");
  const auto sens = ReadCsv(r.dir + "/sensing.csv");
  ASSERT_EQ(ctrl.size(), ref.size()) << ReadFile(r.control_log);
  ASSERT_EQ(sens.size(), ref.size()) << ReadFile(r.sensing_log);
  double max_diff = 0.0;
  auto cmp = [&max_diff](double a, double b) {
    const double d = std::abs(a - b) / std::max(1.0, std::abs(b));
    max_diff = std::max(max_diff, std::isnan(a) != std::isnan(b) ? 1.0 : (std::isnan(a) ? 0.0 : d));
  };
  for (std::size_t k = 0; k < ref.size(); ++k) {
    ASSERT_EQ(ctrl[k].size(), 8u);
    ASSERT_EQ(sens[k].size(), 9u);
    for (int a = 0; a < 3; ++a) cmp(std::stod(ctrl[k][static_cast<std::size_t>(1 + a)]), ref[k].setpoint[a]);
    cmp(std::stod(ctrl[k][4]), ref[k].index);
    for (int a = 0; a < 3; ++a) cmp(std::stod(sens[k][static_cast<std::size_t>(1 + a)]), ref[k].position[a]);
    EXPECT_EQ(std::stoi(sens[k][4]), ref[k].geolocated) << "step " << k;
    cmp(std::stod(sens[k][6]), ref[k].max_geolocation_error_m);
    cmp(std::stod(sens[k][7]), ref[k].truth_metrics.mean_j);
    cmp(std::stod(sens[k][8]), ref[k].truth_metrics.max_j);
    EXPECT_EQ(std::stoi(sens[k][4]), 4) << "step " << k;
  }
  EXPECT_LE(max_diff, 1e-9);
  std::cout << "max relative difference to the in-process run: " << max_diff << "\n";
}

/// The last line of a process log that is a JSON object: the chameleon services' summary.
nlohmann::json SummaryLine(const std::string& log) {
  nlohmann::json summary;
  std::istringstream lines(log);
  for (std::string line; std::getline(lines, line);) {
    if (!line.empty() && line.front() == '{') summary = nlohmann::json::parse(line, nullptr, false);
  }
  return summary;
}

TEST(ChameleonServices, Experiment1OptUniformFastDdsMatchesInProcess) {
  RunResult r;
  RunPair("fastdds", 161, "opt-uniform", &r);
  CheckAgainstInProcess(r, Strategy::kOptUniform);
}

TEST(ChameleonServices, Experiment1OptMinMaxCycloneMatchesInProcess) {
  RunResult r;
  RunPair("cyclonedds", 162, "opt-minmax", &r);
  CheckAgainstInProcess(r, Strategy::kOptMinMax);
}

TEST(ChameleonServices, Experiment1MixedVendorsMatchesInProcess) {
  RunResult r;
  RunPair("mixed", 166, "opt-uniform", &r);
  CheckAgainstInProcess(r, Strategy::kOptUniform);
}

// A chameleon and a bearing-only swarm, two `swarmtrack launch`es (Cyclone DDS, Fast DDS) on one domain
// and prefix share world target 0 (scenarios/chameleon/shared-eight.toml): the chameleon cannot
// see it at first (an in-process run alone never does, see the unit test), uses vehicle 0's
// estimate of it from the first step on, and flies until its own cameras geolocate it.
TEST(ChameleonServices, SharesATargetWithABearingOnlySwarm) {
  const std::string bin = Env("SWARMTRACK_BIN_DIR");
  const std::string src = Env("SWARMTRACK_SOURCE_DIR");
  ASSERT_FALSE(bin.empty());
  const std::string dir = test::MakeTempDir("chameleon-shared");
  ASSERT_FALSE(dir.empty());
  const std::string domain = "165", prefix = "shared" + std::to_string(::getpid()) + "/";
  const std::string scenario = src + "/scenarios/chameleon/shared-eight.toml";
  // The chameleon through `swarmtrack launch --vehicle 9 --peers 0:0` (its lease, which is also
  // the peer lease, long enough for the swarm's start-up on a loaded host).
  const pid_t cham = Spawn({bin + "/swarmtrack", "launch", scenario, "--dds", "cyclonedds", "--domain", domain,
                            "--prefix", prefix, "--vehicle", "9", "--peers", "0:0", "--lease", "30", "--run-dir",
                            dir + "/chameleon", "--json", dir + "/chameleon.json", "--quiet"},
                           dir + "/chameleon.log");
  ASSERT_GT(cham, 0);
  // The swarm after the chameleon, its estimators waiting for the chameleon's reader before the
  // first step (--estimate-readers 1). Without that wait the swarm started once its own processes
  // had matched; in lockstep it ran 6 s of simulated time on before the chameleon's reader matched
  // vehicle 0's writer (CI, stop 21: 38 and 44 of 50 steps shared), and the estimates before never
  // reach it.
  const pid_t swarm = Spawn({bin + "/swarmtrack", "launch", src + "/scenarios/paper/tracking-eight.toml", "--dds",
                             "fastdds", "--domain", domain, "--prefix", prefix, "--set", "duration_s=30", "--run-dir",
                             dir + "/swarm", "--json", dir + "/swarm.json", "--estimate-readers", "1", "--quiet"},
                            dir + "/swarm.log");
  ASSERT_GT(swarm, 0);
  EXPECT_EQ(WaitExit(cham), 0) << ReadFile(dir + "/chameleon.log");
  EXPECT_EQ(WaitExit(swarm), 0) << ReadFile(dir + "/swarm.log");

  const auto ctrl = ReadCsv(dir + "/chameleon/chameleon_control_v9.csv");
  const auto sens = ReadCsv(dir + "/chameleon/chameleon_sensing_v9.csv");
  const std::string log = ReadFile(dir + "/chameleon/chameleon-control-9.log");
  ASSERT_EQ(ctrl.size(), 50u) << log;
  ASSERT_EQ(sens.size(), 50u) << ReadFile(dir + "/chameleon/chameleon-sensing-9.log");
  int shared_steps = 0, first_seen = -1;
  for (std::size_t k = 0; k < ctrl.size(); ++k) {
    ASSERT_EQ(ctrl[k].size(), 8u);
    const int from_peers = std::stoi(ctrl[k][6]);
    shared_steps += from_peers == 1 ? 1 : 0;
    if (from_peers == 1) {
      EXPECT_EQ(std::stoi(ctrl[k][5]), 3) << "step " << k << ": the shared target is used";
    }
    if (first_seen < 0 && std::stoi(sens[k][4]) == 3) first_seen = static_cast<int>(k);
  }
  EXPECT_EQ(std::stoi(sens[0][4]), 2) << "target 0 is out of sight at the start";
  EXPECT_EQ(shared_steps, 50) << "the swarm's estimate of target 0 reached the chameleon at every step";
  EXPECT_GT(first_seen, 0) << "the chameleon's own cameras never found target 0";
  // The control's summary line: no peer dropped, no estimate rejected.
  const nlohmann::json summary = SummaryLine(log);
  ASSERT_TRUE(summary.is_object()) << log;
  EXPECT_EQ(summary.value("peer_drops", -1), 0) << log;
  EXPECT_EQ(summary.value("estimates_rejected", -1), 0) << log;
  std::cout << "shared steps " << shared_steps << " of 50; target 0 first geolocated at step " << first_seen << "\n";
}

// The wait the test above relies on: a swarm told of an estimate reader outside it does not start
// without it (here none comes); each estimator says which readers it missed.
TEST(ChameleonServices, SwarmWaitsForTheEstimateReadersItIsTold) {
  const std::string bin = Env("SWARMTRACK_BIN_DIR");
  ASSERT_FALSE(bin.empty());
  const std::string dir = test::MakeTempDir("chameleon-await");
  ASSERT_FALSE(dir.empty());
  const pid_t swarm = Spawn(
      {bin + "/swarmtrack", "launch", Env("SWARMTRACK_SOURCE_DIR") + "/scenarios/paper/tracking-eight.toml", "--domain",
       "168", "--estimate-readers", "1", "--discovery-timeout", "3", "--run-dir", dir + "/swarm", "--quiet"},
      dir + "/swarm.log");
  ASSERT_GT(swarm, 0);
  EXPECT_NE(WaitExit(swarm), 0) << ReadFile(dir + "/swarm.log");
  const std::string log = ReadFile(dir + "/swarm/estimator-0.log");
  EXPECT_NE(log.find("discovery timeout: shared target_estimate readers matched 0 of 1"), std::string::npos) << log;
  EXPECT_FALSE(std::filesystem::exists(dir + "/swarm/estimates-v0.csv")) << "estimator 0 ran a step";
}

// Two chameleons fly Experiment 1 (vehicle 0 on Fast DDS, vehicle 1 on Cyclone DDS, other pixel
// noise seeds), each fusing the other's estimates of every target (--peers). They pace each other
// through the estimates (no clock process) and give the numbers of the in-process team run.
TEST(ChameleonServices, TwoChameleonsShareEveryTargetLikeTheInProcessTeam) {
  const std::string bin = Env("SWARMTRACK_BIN_DIR");
  ASSERT_FALSE(bin.empty());
  const std::string dir = test::MakeTempDir("chameleon-team");
  ASSERT_FALSE(dir.empty());
  std::vector<pid_t> pids;
  std::vector<std::string> logs;
  for (int v = 0; v < 2; ++v) {
    const std::string vs = std::to_string(v);
    const std::vector<std::string> common{"--vehicle", vs, "--scenario", Scenario(), "--dds",
                                          v == 0 ? "fastdds" : "cyclonedds", "--domain", "167",
                                          "--discovery-timeout", "30", "--step-timeout", "30"};
    std::vector<std::string> c{bin + "/swarmtrack-chameleon-control"};
    c.insert(c.end(), common.begin(), common.end());
    for (const auto& a : {std::string("--peers"), std::to_string(1 - v), std::string("--peer-lease"), std::string("30"),
                          std::string("--out"), dir + "/control" + vs + ".csv"}) {
      c.push_back(a);
    }
    std::vector<std::string> s{bin + "/swarmtrack-chameleon-sensing"};
    s.insert(s.end(), common.begin(), common.end());
    for (const auto& a : {std::string("--seed"), std::to_string(1 + v), std::string("--consumers"), std::string("2"),
                          std::string("--out"), dir + "/sensing" + vs + ".csv"}) {
      s.push_back(a);
    }
    logs.push_back(dir + "/control" + vs + ".log");
    pids.push_back(Spawn(c, logs.back()));
    logs.push_back(dir + "/sensing" + vs + ".log");
    pids.push_back(Spawn(s, logs.back()));
  }
  for (std::size_t i = 0; i < pids.size(); ++i) {
    ASSERT_GT(pids[i], 0);
    EXPECT_EQ(WaitExit(pids[i]), 0) << ReadFile(logs[i]);
  }
  auto loaded = LoadChameleonScenario(Scenario());
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  ChameleonScenario sc = std::move(loaded).value();
  std::vector<VehicleConfig> team{sc.vehicle, sc.vehicle};
  team[0].vehicle = 0;
  team[0].seed = 1;
  team[1].vehicle = 1;
  team[1].seed = 2;
  const auto ref = RunInProcessTeam(sc, team, sc.steps);
  const auto alone = RunInProcess(sc, sc.steps);
  double max_diff = 0.0, max_alone_diff = 0.0;
  for (int v = 0; v < 2; ++v) {
    const auto ctrl = ReadCsv(dir + "/control" + std::to_string(v) + ".csv");
    ASSERT_EQ(ctrl.size(), ref[static_cast<std::size_t>(v)].size()) << ReadFile(logs[static_cast<std::size_t>(2 * v)]);
    for (std::size_t k = 0; k < ctrl.size(); ++k) {
      const auto& r = ref[static_cast<std::size_t>(v)][k];
      EXPECT_EQ(std::stoi(ctrl[k][6]), ref[static_cast<std::size_t>(1 - v)][k].geolocated)
          << "vehicle " << v << " step " << k << ": one report per target the peer geolocated";
      for (int a = 0; a < 3; ++a) {
        const double got = std::stod(ctrl[k][static_cast<std::size_t>(1 + a)]);
        max_diff = std::max(max_diff, std::abs(got - r.setpoint[a]) / std::max(1.0, std::abs(r.setpoint[a])));
        if (v == 0) max_alone_diff = std::max(max_alone_diff, std::abs(got - alone[k].setpoint[a]));
      }
    }
  }
  EXPECT_LE(max_diff, 1e-9) << "against the in-process team run";
  EXPECT_GT(max_alone_diff, 1e-6) << "fusing the peer's estimates changed nothing: were they used?";
  std::cout << "max relative difference to the in-process team run: " << max_diff
            << "; vehicle 0 vs flying alone: up to " << max_alone_diff << " m\n";
}

// Malformed estimates are rejected, foreign ones ignored, both counted, and change nothing. The injector is
// "peer" vehicle 9 sharing target 0 (--peers 9:0): the control process then waits until its
// reader matched the injector's writer before the run starts, so the injected samples reach it
// during the run (no timing assumption beyond reliable delivery to a matched reader). The
// injector never sends a valid estimate, so it is dropped as a lagging peer after --peer-lease and
// the numbers stay those of the in-process run.
TEST(ChameleonServices, BadWireInputIsRejectedAndCounted) {
  RunResult r;
  std::unique_ptr<transport::Transport> t;
  std::unique_ptr<transport::Writer<protocol::TargetEstimatePacket>> w;
  RunPair("fastdds", 163, "opt-uniform", &r, [&] {
    transport::TransportOptions o;
    o.domain_id = 163;
    o.name = "chameleon-injector";
    auto made = transport::MakeTransport(transport::Vendor::kFastDds, o);
    ASSERT_TRUE(made.ok());
    t = std::move(made).value();
    auto cw = t->CreateWriter<protocol::TargetEstimatePacket>(
        {.topic = std::string(kSharedEstimateTopic), .qos = service::SharedEstimateQos()});
    ASSERT_TRUE(cw.ok());
    w = std::move(cw).value();
    auto matched = w->WaitForReaders(1, std::chrono::seconds(20));  // the control's reader
    ASSERT_TRUE(matched.ok() && matched.value());
    TargetEstimate e;
    e.source = EstimateSource::kCentral;
    e.position = Vec3(1.0, 2.0, 0.0);
    e.variance_m2 = 0.01;
    auto nan = EncodeEstimate(9, 0, 0, 0.5, e, 1);
    nan.position.x() = kNaN;  // not finite
    auto indefinite = EncodeEstimate(9, 0, 0, 0.5, e, 2);
    indefinite.covariance(0, 1) = indefinite.covariance(1, 0) = 5.0;  // symmetric, not positive definite
    auto impostor = EncodeEstimate(0, 7, 0, 0.5, e, 3);  // "own" estimate of a target not in the scenario
    auto unshared = EncodeEstimate(9, 2, 0, 0.5, e, 4);  // peer 9 shares target 0 only: ignored
    auto foreign = EncodeEstimate(8, 0, 0, 0.5, e, 1);   // vehicle 8 is not in --peers: ignored
    for (const auto& p : {nan, indefinite, impostor, unshared, foreign}) ASSERT_TRUE(w->Write(p).ok());
  }, {"--peers", "9:0", "--peer-lease", "0.1"});
  const std::string log = ReadFile(r.control_log);
  const nlohmann::json summary = SummaryLine(log);
  ASSERT_TRUE(summary.is_object()) << log;
  EXPECT_EQ(summary.value("estimates_rejected", -1), 3) << log;
  EXPECT_EQ(summary.value("estimates_ignored", -1), 2) << log;
  EXPECT_NE(log.find("peer 9 has not reached"), std::string::npos) << log;
  CheckAgainstInProcess(r, Strategy::kOptUniform);
}

TEST(ChameleonServices, BadArgumentsExitTwo) {
  const std::string bin = Env("SWARMTRACK_BIN_DIR");
  const std::string dir = test::MakeTempDir("chameleon-args");
  ASSERT_FALSE(dir.empty());
  std::ofstream(dir + "/bad.toml") << "steps = 10\n[[targets]]\nkind = \"spiral\"\n";
  struct Case {
    std::string binary;
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases{
      {"control", {"--vehicle", "0", "--scenario", Scenario(), "--strategy", "best"}, "--strategy"},
      {"control", {"--vehicle", "0", "--scenario", Scenario(), "--peers", "0"}, "--peers"},
      {"control", {"--vehicle", "0", "--scenario", Scenario(), "--peers", "1:7"}, "target '7'"},
      {"control", {"--vehicle", "0", "--scenario", Scenario(), "--peers", "1,1"}, "twice"},
      {"sensing", {"--vehicle", "0", "--scenario", dir + "/nope.toml"}, "--scenario"},
      {"sensing", {"--vehicle", "0", "--scenario", dir + "/bad.toml"}, "kind"},
      {"sensing", {"--vehicle", "0", "--scenario", Scenario(), "--steps", "0"}, "--steps"},
      {"sensing", {"--vehicle", "0", "--scenario", Scenario(), "--domain", "999"}, "--domain"},
      {"control", {"--scenario", Scenario()}, "vehicle"},
  };
  for (const auto& c : cases) {
    std::vector<std::string> a{bin + "/swarmtrack-chameleon-" + c.binary};
    for (const auto& x : c.args) a.push_back(x);
    const std::string log = dir + "/args.log";
    const pid_t p = Spawn(a, log);
    ASSERT_GT(p, 0);
    EXPECT_EQ(WaitExit(p), 2) << c.binary << " " << c.message;
    EXPECT_NE(ReadFile(log).find(c.message), std::string::npos) << ReadFile(log);
  }
  // The launcher: --peers / --vehicle belong to chameleon scenarios; --estimate-readers counts.
  const std::string eight = Env("SWARMTRACK_SOURCE_DIR") + "/scenarios/paper/tracking-eight.toml";
  const std::vector<std::pair<std::vector<std::string>, std::string>> launches{
      {{bin + "/swarmtrack", "launch", eight, "--peers", "0:0"}, "chameleon scenarios"},
      {{bin + "/swarmtrack", "launch", eight, "--estimate-readers", "-1"}, "--estimate-readers"},
      {{bin + "/swarmtrack-estimator", "--vehicle", "0", "--scenario", eight, "--estimate-readers", "2000"},
       "--estimate-readers"},
  };
  for (const auto& [argv, message] : launches) {
    const std::string log = dir + "/launch.log";
    const pid_t p = Spawn(argv, log);
    ASSERT_GT(p, 0);
    EXPECT_EQ(WaitExit(p), 2) << argv[0] << ": " << message;
    EXPECT_NE(ReadFile(log).find(message), std::string::npos) << ReadFile(log);
  }
}

}  // namespace
}  // namespace swarmtrack::chameleon
