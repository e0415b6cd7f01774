// Fault checks of the distributed run (issue 3 "Checks" 2-5), each on its own DDS domain:
//   HostileWriter            NaN / out-of-range / wrong-sender / replayed / duplicate samples on every
//                            topic: all rejected and counted, nothing crashes, no NaN estimate, and the
//                            estimates are exactly those of a clean run (nothing bogus was used).
//   EstimatorCrashAndRejoin  SIGKILL one estimator mid-run: the others keep tracking; restarted, it
//                            rejoins and re-converges.
//   AttackImpersonate        a participant sending vehicle 2's estimate, setpoint and step-done: the
//                            world takes them only from vehicle 2's own writers.
//   LaunchRestartsCrashedEstimator  the same kill under `launch --restart on-failure`: restarted by
//                            launch's supervisor, it rejoins and re-converges; exit 0, the restart counted.
//   RendezvousRange          rendezvous-static (shortened): no estimator accepts a packet from beyond
//                            C_r, and every vehicle reaches the circle.
//   Loss20Percent            20 % emulated loss on every link still converges.
//   RealtimeConverges        --realtime (wall clock at dt): converges, paced to the wall clock (never
//                            faster), nothing dropped; no delay configured, so no sample was delayed.
//   RealtimeWithRadioDelay   --realtime with 20 ms + U[0, 5 ms) + 10 us/m emulated delay on every radio
//                            link: converges, every link's delay counters show the delay.
// Synchronisation is on the run's own clock (a DDS reader of the lockstep ticks) and on process exit,
// never on sleeps.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "swarmtrack/report/report.h"
#include "swarmtrack/scenario/scenario.h"
#include "swarmtrack/service/service.h"
#include "swarmtrack/sim/simulation.h"
#include "swarmtrack/test_support/result.h"
#include "swarmtrack/test_support/support.h"
#include "swarmtrack/transport/transport.h"

namespace swarmtrack {
namespace {

namespace st = transport;
using nlohmann::json;
using namespace std::chrono_literals;

using test::Env;
using test::ReadFile;
using test::Spawn;
using test::WaitExit;

std::vector<std::string> Cmdline(pid_t pid) {
  const std::string raw = ReadFile("/proc/" + std::to_string(pid) + "/cmdline");
  std::vector<std::string> out;
  std::string cur;
  for (char c : raw) {
    if (c == '\0') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  return out;
}

/// The pid of the running process whose command line contains every needle.
pid_t FindProcess(const std::vector<std::string>& needles) {
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmd = ReadFile(e.path().string() + "/cmdline");
    for (auto& c : cmd) c = c == '\0' ? ' ' : c;
    bool all = !cmd.empty();
    for (const auto& n : needles) all = all && cmd.find(n) != std::string::npos;
    if (all) return static_cast<pid_t>(std::stol(name));
  }
  return -1;
}

/// The command line recorded for process `name` in a run folder's commands.sh (the supervisor's:
/// "# name" followed by the line).
std::string CommandOf(const std::string& file, const std::string& name) {
  std::istringstream in(ReadFile(file));
  std::string line;
  while (std::getline(in, line)) {
    if (line == "# " + name && std::getline(in, line)) return line;
  }
  return "";
}

/// One `swarmtrack launch` run in the background.
struct LaunchRun {
  std::string dds;
  int domain = 0;
  std::string prefix;
  std::string dir;
  pid_t pid = -1;

  LaunchRun(const std::string& name, std::string vendor, int dom, const std::string& scenario,
            const std::vector<std::string>& sets, const std::vector<std::string>& extra = {})
      : dds(std::move(vendor)), domain(dom) {
    prefix = "fault" + std::to_string(getpid()) + name + "/";
    dir = "/tmp/swarmtrack-fault-" + name + "-" + std::to_string(getpid());
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    std::vector<std::string> a{Env("SWARMTRACK_BIN_DIR") + "/swarmtrack",
                               "launch",
                               Env("SWARMTRACK_SOURCE_DIR") + "/scenarios/" + scenario,
                               "--quiet",
                               "--dds",
                               dds,
                               "--domain",
                               std::to_string(domain),
                               "--prefix",
                               prefix,
                               "--run-dir",
                               dir,
                               "--json",
                               dir + "/report.json"};
    for (const auto& s : sets) {
      a.push_back("--set");
      a.push_back(s);
    }
    for (const auto& e : extra) a.push_back(e);
    pid = Spawn(a, dir + ".out");
  }
  int Wait() { return WaitExit(pid); }
  json Report() const { return swarmtrack::report::ReadJsonFile(dir + "/report.json"); }
  json Result() const { return swarmtrack::report::ReadJsonFile(dir + "/result.json"); }
  json Counters(const std::string& what, int v) const {
    return swarmtrack::report::ReadJsonFile(dir + "/counters" + what + "-v" + std::to_string(v) + ".json");
  }
  std::string Where() const { return "see " + dir + ".out and " + dir + "/*.log"; }
};

/// Follows the run's lockstep clock over DDS (event-driven).
class ClockWatch {
 public:
  ClockWatch(st::Vendor vendor, int domain, const std::string& prefix) {
    st::TransportOptions o;
    o.domain_id = static_cast<std::uint32_t>(domain);
    o.topic_prefix = prefix;
    o.name = "fault-test-clock";
    auto t = st::MakeTransport(vendor, o);
    if (!t.ok()) return;
    t_ = std::move(t).value();
    auto r = t_->CreateReader<st::ClockTickPacket>();
    if (r.ok()) reader_ = std::move(r).value();
  }
  /// Blocks until a tick with step >= `step` (true) or a stop tick / the timeout (false).
  bool WaitStep(std::uint64_t step, std::chrono::seconds timeout) {
    if (!reader_) return false;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      auto got = reader_->WaitTake(200ms);
      if (!got.ok()) return false;
      for (const auto& t : got.value()) {
        if (t.header.sender != protocol::kWorldSender) continue;
        if (t.stop) return false;
        if (t.step == swarmtrack::service::kStandbyStep) continue;  // not started yet
        last_ = std::max(last_, t.step);
      }
      if (last_ >= step) return true;
    }
    return false;
  }

 private:
  std::unique_ptr<st::Transport> t_;
  std::unique_ptr<st::Reader<st::ClockTickPacket>> reader_;
  std::uint64_t last_ = 0;
};

std::uint64_t Sum(const json& counters, const char* field) {
  std::uint64_t s = 0;
  if (!counters.is_object()) return 0;
  for (const auto& [sender, c] : counters.items()) s += c.value(field, std::uint64_t{0});
  return s;
}

/// A number field, NaN when missing or null (a run that produced no estimate has "rmse_m": null).
double Num(const json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : kNaN;
}

double ReferenceRmse(const std::string& scenario, const std::vector<std::string>& sets, const std::string& dir) {
  std::string cmd = Env("SWARMTRACK_BIN_DIR") + "/swarmtrack simulate " + Env("SWARMTRACK_SOURCE_DIR") + "/scenarios/" +
                    scenario + " --runs 1 --quiet --json " + dir + "/reference.json";
  for (const auto& s : sets) cmd += " --set " + s;
  cmd += " > /dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0) return kNaN;
  const json j = swarmtrack::report::ReadJsonFile(dir + "/reference.json");
  return j.value("rmse_m", kNaN);
}

TEST(ServicesFault, HostileWriter) {
  const std::vector<std::string> sets{"vehicles=5", "duration_s=30", "metrics.steady_after_s=10"};
  LaunchRun run("hostile", "fastdds", 174, "paper/tracking-eight.toml", sets);
  // A Cyclone participant attacking a Fast DDS swarm: the attack goes through vendor interop too.
  const pid_t hostile = Spawn({SWARMTRACK_HOSTILE_PATH, "--dds", "cyclonedds", "--domain", "174", "--prefix",
                               run.prefix, "--vehicles", "5", "--timeout-s", "80"},
                              run.dir + "/hostile.log");
  ASSERT_EQ(run.Wait(), 0) << run.Where();
  kill(hostile, SIGTERM);  // it normally exits on the stop tick already
  WaitExit(hostile);
  const std::string hostile_log = ReadFile(run.dir + "/hostile.log");
  ASSERT_NE(hostile_log.find("SENT "), std::string::npos) << hostile_log;
  const auto sent = std::stoull(hostile_log.substr(hostile_log.find("SENT ") + 5));
  EXPECT_GT(sent, 1000U);

  const json r = run.Report();
  const json res = run.Result();
  EXPECT_EQ(r.value("process_failures", -1), 0);
  EXPECT_EQ(res.value("steps", 0), res.value("total_steps", 1));
  EXPECT_EQ(res.value("nan_estimates", 1), 0);
  EXPECT_TRUE(res.value("converged", false));
  EXPECT_EQ(res["dropped"].size(), 0U) << res["dropped"];
  // Counted at every kind of receiver.
  EXPECT_GT(res.value("estimates_rejected", 0), 0);
  EXPECT_GT(res.value("setpoints_rejected", 0), 0);
  EXPECT_GT(res.value("step_done_rejected", 0), 0);
  for (int v = 0; v < 5; ++v) {
    const json e = run.Counters("", v);
    EXPECT_GT(Sum(e["consensus"], "rejected"), 0U) << "estimator " << v;
    EXPECT_GT(Sum(e["vehicle_state"], "rejected"), 0U) << "estimator " << v;
    EXPECT_EQ(e.value("nan_estimates", 1), 0);
    for (const auto& [sender, c] : e["consensus"].items()) {
      if (std::stoi(sender) >= 5) {
        EXPECT_EQ(c.value("accepted", 1), 0) << "estimator " << v << " <- " << sender;
      }
    }
    const json s = run.Counters("-sensing", v);
    EXPECT_GT(Sum(s["ground_truth"], "rejected"), 0U) << "sensing " << v;
    const json c = run.Counters("-control", v);
    EXPECT_GT(Sum(c["vehicle_state"], "rejected"), 0U) << "control " << v;
  }
  // Nothing bogus was used: the accuracy is a clean in-process run's. Not bit-exact: the flood
  // (~30k extra samples in a few seconds) can delay a genuine packet past an estimator's round
  // deadline on a loaded 2-core host (then that round goes without it, as on a lossy link).
  const double ref = ReferenceRmse("paper/tracking-eight.toml", sets, run.dir);
  EXPECT_NEAR(res.value("rmse_m", kNaN), ref, 0.05);
}

// One targeted attack of the hostile writer (issue 13) on a 5-vehicle tracking-eight swarm. Each
// failed before the admission checks (protocol/admission.h): see the figures in the README.
struct AttackRun {
  json res;
  json report;
  int exit = -1;
  double ref = kNaN;
  std::string where;
  std::string hostile_log;
  std::vector<json> estimators, controls, sensings;
};

AttackRun RunAttack(const std::string& name, const std::string& dds, int domain, const std::string& attack,
                    const std::vector<std::string>& sets) {
  AttackRun a;
  LaunchRun run(name, dds, domain, "paper/tracking-eight.toml", sets);
  const std::string other = dds == "fastdds" ? "cyclonedds" : "fastdds";
  const pid_t hostile = Spawn({SWARMTRACK_HOSTILE_PATH, "--dds", other, "--domain", std::to_string(domain), "--prefix",
                               run.prefix, "--vehicles", "5", "--timeout-s", "300", "--attack", attack},
                              run.dir + "/hostile.log");
  a.exit = run.Wait();
  kill(hostile, SIGTERM);  // it normally exits on the stop tick already
  WaitExit(hostile);
  a.hostile_log = ReadFile(run.dir + "/hostile.log");
  a.where = run.Where();
  a.res = run.Result();
  a.report = run.Report();
  for (int v = 0; v < 5; ++v) {
    a.estimators.push_back(run.Counters("", v));
    a.controls.push_back(run.Counters("-control", v));
    a.sensings.push_back(run.Counters("-sensing", v));
  }
  a.ref = ReferenceRmse("paper/tracking-eight.toml", sets, run.dir);
  std::cerr << name << ": rmse " << Num(a.res, "rmse_m") << " m (clean in-process " << a.ref << " m), steps "
            << a.res.value("steps", 0) << " of " << a.res.value("total_steps", 0) << ", dropped " << a.res["dropped"]
            << ", wall " << Num(a.res, "wall_s") << " s\n";
  return a;
}

/// The run was not disturbed: every step, nobody dropped, launch exit 0, accuracy of a clean run.
void ExpectUndisturbed(const AttackRun& a) {
  EXPECT_EQ(a.exit, 0) << a.where;
  EXPECT_EQ(a.res.value("steps", 0), a.res.value("total_steps", 1)) << a.where;
  EXPECT_EQ(a.res["dropped"].size(), 0U) << a.res["dropped"];
  EXPECT_EQ(a.report.value("process_failures", -1), 0);
  EXPECT_TRUE(a.res.value("converged", false));
  EXPECT_NE(a.hostile_log.find("SENT "), std::string::npos) << a.hostile_log;
  // Measured equal to the clean run's (0.239651 m); 1 cm of slack for a genuine packet that a loaded
  // host delays past a round deadline. Re-stamped copies used (before the fix) gave 0.267 m.
  EXPECT_NEAR(Num(a.res, "rmse_m"), a.ref, 0.01) << a.where;
  for (std::size_t v = 0; v < 5; ++v) {
    EXPECT_LE(a.estimators[v].value("round_timeouts", 99), 3) << "estimator " << v << "; " << a.where;
  }
}

const std::vector<std::string> kAttackSets{"vehicles=5", "duration_s=20", "metrics.steady_after_s=10"};

TEST(ServicesFault, AttackStateFarFuture) {
  // Five VehicleStates of vehicle 2 with step 2^62: before, every later genuine state of vehicle 2
  // was a "replay", control-2 had no own state and the world dropped it at every step.
  const AttackRun a = RunAttack("statefuture", "cyclonedds", 43, "state-future", kAttackSets);
  ExpectUndisturbed(a);
  std::uint64_t outside = 0;
  for (std::size_t v = 0; v < 5; ++v) {
    outside += a.controls[v]["admission"]["vehicle_state"].value("outside_window", std::uint64_t{0});
    outside += a.estimators[v]["admission"]["vehicle_state"].value("outside_window", std::uint64_t{0});
  }
  EXPECT_GT(outside, 0U) << "the forged states never arrived: the test proves nothing; " << a.where;
}

TEST(ServicesFault, AttackConsensusAhead) {
  // Per tick, consensus packets keyed (k + 1, exchange 2, round 255) for every vehicle: before, they
  // made every genuine packet of the next step a "replay" (146-212 round timeouts per estimator).
  const AttackRun a = RunAttack("consensusahead", "fastdds", 44, "consensus-ahead", kAttackSets);
  ExpectUndisturbed(a);
  std::uint64_t rejected = 0;
  for (std::size_t v = 0; v < 5; ++v) rejected += Sum(a.estimators[v]["consensus"], "rejected");
  EXPECT_GT(rejected, 100U) << a.where;
}

TEST(ServicesFault, AttackRestamp) {
  // Vehicle 2's consensus packets re-stamped for the current step, sent before the genuine ones:
  // before, the first copy was used and the genuine one rejected as a duplicate (RMSE 0.774 m
  // against 0.2285 m over 40 s).
  const AttackRun a = RunAttack("restamp", "cyclonedds", 45, "restamp", kAttackSets);
  ExpectUndisturbed(a);
  std::uint64_t foreign = 0;
  for (std::size_t v = 0; v < 5; ++v) {
    if (v == 2) continue;
    foreign += a.estimators[v]["admission"]["consensus"].value("foreign_writer", std::uint64_t{0});
  }
  EXPECT_GT(foreign, 100U) << "re-stamped copies counted as foreign; " << a.where;
}

TEST(ServicesFault, AttackStop) {
  // One ClockTick with stop = true and the world's sender id at step 50: before, every vehicle
  // process exited 0, the world ran the other steps empty and launch exited 0.
  const AttackRun a = RunAttack("stop", "fastdds", 46, "stop", kAttackSets);
  ExpectUndisturbed(a);
  const auto total = a.res.value("total_steps", 0);
  std::uint64_t ignored = 0;
  for (std::size_t v = 0; v < 5; ++v) {
    EXPECT_EQ(a.estimators[v].value("steps", 0), total) << "estimator " << v << " stopped early; " << a.where;
    ignored += a.estimators[v]["admission"].value("clock_foreign_writer", std::uint64_t{0});
    ignored += a.controls[v]["admission"].value("clock_foreign_writer", std::uint64_t{0});
    ignored += a.sensings[v]["admission"].value("clock_foreign_writer", std::uint64_t{0});
  }
  EXPECT_GE(ignored, 15U) << "every process saw and ignored the forged stop; " << a.where;
}

TEST(ServicesFault, AttackImpersonate) {
  // From step 20, per tick, vehicle 2's estimate, setpoint and the step-done of its three processes,
  // well-formed and for the current step, sent on the tick (so before the genuine ones): the world
  // takes each of them only from the writer bound to vehicle 2 since start-up / step 0 (before:
  // the world took the forged samples for vehicle 2's: RMSE 1.338 m against 0.2397 m clean).
  const AttackRun a = RunAttack("impersonate", "cyclonedds", 152, "impersonate", kAttackSets);
  ExpectUndisturbed(a);
  for (const char* what : {"estimate", "setpoint", "step_done"}) {
    const json pin = a.res.value("admission", json::object()).value(what, json::object());
    EXPECT_GT(pin.value("foreign_writer", std::uint64_t{0}), 100U)
        << what << ": the forged samples were not counted as foreign; " << a.where;
  }
}

TEST(ServicesFault, LaunchInterrupted) {
  // Ctrl-C (SIGINT to the launcher): exit 130, and the report says it was interrupted and how far
  // it got (before: exit 0, nothing in the report).
  const std::vector<std::string> sets{"vehicles=3", "duration_s=60", "metrics.steady_after_s=10"};
  LaunchRun run("interrupt", "cyclonedds", 47, "paper/tracking-eight.toml", sets);
  ClockWatch clock(st::Vendor::kCycloneDds, 47, run.prefix);
  ASSERT_TRUE(clock.WaitStep(20, 60s)) << run.Where();
  ASSERT_EQ(kill(run.pid, SIGINT), 0);
  EXPECT_EQ(run.Wait(), 130) << run.Where();
  const json r = run.Report();
  ASSERT_TRUE(r.is_object()) << "no report after an interrupt; " << run.Where();
  EXPECT_TRUE(r.value("interrupted", false)) << r.dump();
  EXPECT_GE(r.value("steps", 0), 20);
  EXPECT_LT(r.value("steps", 1200), r.value("total_steps", 0)) << r.dump();
  const std::string out = ReadFile(run.dir + ".out");
  EXPECT_NE(out.find("interrupted         yes"), std::string::npos) << out;
}

/// Blocks until process `pid` (not a child of ours) is gone, or the timeout (event-driven: a pidfd).
bool WaitGone(pid_t pid, std::chrono::milliseconds timeout) {
  const int fd = static_cast<int>(syscall(SYS_pidfd_open, pid, 0));
  if (fd < 0) return errno == ESRCH;
  pollfd p{fd, POLLIN, 0};
  const int rc = poll(&p, 1, static_cast<int>(timeout.count()));
  close(fd);
  return rc == 1;
}

TEST(ServicesFault, LauncherKilledChildrenStop) {
  // kill -9 of the launcher: its children stop (before: all 16 flew on to the end, headless).
  const std::vector<std::string> sets{"vehicles=3", "duration_s=600", "metrics.steady_after_s=10"};
  LaunchRun run("orphans", "fastdds", 48, "paper/tracking-eight.toml", sets);
  ClockWatch clock(st::Vendor::kFastDds, 48, run.prefix);
  ASSERT_TRUE(clock.WaitStep(10, 60s)) << run.Where();
  std::vector<pid_t> children;
  for (const char* who : {"swarmtrack-world", "swarmtrack-sensing", "swarmtrack-estimator", "swarmtrack-control"}) {
    const pid_t p = FindProcess({who, run.prefix});
    ASSERT_GT(p, 0) << who;
    children.push_back(p);
  }
  ASSERT_EQ(kill(run.pid, SIGKILL), 0);
  EXPECT_EQ(run.Wait(), 128 + SIGKILL);
  for (pid_t p : children) EXPECT_TRUE(WaitGone(p, 30000ms)) << "pid " << p << " still runs; " << run.Where();
  for (int i = 0; i < 12; ++i) {  // whatever is left (normally nothing): do not leave it to fly
    const pid_t p = FindProcess({"swarmtrack-", run.prefix});
    if (p <= 0) break;
    // The other children got the same PDEATHSIG: one may still be on its way out when the four
    // above are gone. Only one still there after the wait is left running.
    if (WaitGone(p, 30000ms)) continue;
    ADD_FAILURE() << "left running: " << p;
    kill(p, SIGKILL);
    WaitGone(p, 5000ms);
  }
}

// A lossy lockstep run equals `swarmtrack simulate` (sim::Simulation, same seed) estimate for
// estimate: whether a packet is lost is a function of (seed, link, packet), never of arrival order
// or timing (before: two identical mixed runs at 30 % loss gave 0.2455 and 0.2449 m, simulate 0.2323 m).
void CheckLossyEquivalence(const std::string& dds, int domain) {
  const std::vector<std::string> sets{"vehicles=5", "duration_s=5", "metrics.steady_after_s=2", "radio.loss=0.3"};
  // A long lease: a loaded host must not drop anybody (a drop is a different run, not a difference).
  LaunchRun run("lossy" + dds, dds, domain, "paper/tracking-eight.toml", sets, {"--lease", "10"});
  ASSERT_EQ(run.Wait(), 0) << run.Where();
  const auto loaded =
      scenario::LoadScenarioWithSets(Env("SWARMTRACK_SOURCE_DIR") + "/scenarios/paper/tracking-eight.toml", sets);
  ASSERT_TRUE(test::Ok(loaded));
  const scenario::Scenario& sc = *loaded;
  sim::Simulation reference(sc, sim::RunSeed(sc.seed, 0), true);
  reference.RunToEnd();
  const auto& trace = reference.trace();
  std::istringstream in(ReadFile(run.dir + "/estimates.csv"));
  std::string line;
  std::getline(in, line);  // header
  double max_diff = 0.0;
  std::size_t rows = 0;
  std::size_t valid = 0;
  while (std::getline(in, line)) {
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ls(line);
    std::size_t k = 0;
    std::size_t i = 0;
    int v = 0;
    std::string xs;
    std::string ys;
    ls >> k >> i >> v >> xs >> ys;
    ASSERT_LT(k, trace.estimate.size());
    ASSERT_LT(i, trace.estimate[k].size());
    const Vec2& ref = trace.estimate[k][i];
    ++rows;
    if (v == 0) {
      EXPECT_FALSE(ref.allFinite()) << "step " << k << " vehicle " << i << ": reference has an estimate";
      continue;
    }
    ++valid;
    ASSERT_TRUE(ref.allFinite()) << "step " << k << " vehicle " << i << ": reference has no estimate";
    const double d = (Vec2(std::stod(xs), std::stod(ys)) - ref).norm();
    max_diff = std::max(max_diff, d);
    ASSERT_LE(d, 1e-6) << "step " << k << " vehicle " << i << " (seed " << sc.seed << "); " << run.Where();
  }
  EXPECT_EQ(rows, trace.estimate.size() * static_cast<std::size_t>(sc.vehicles));
  EXPECT_GT(valid, rows / 2);
  // The loss really happened (about 30 % of the consensus packets that arrived in range).
  std::uint64_t arrived = 0;
  std::uint64_t lost = 0;
  for (int v = 0; v < 5; ++v) {
    const json e = run.Counters("", v);
    arrived += Sum(e["consensus"], "received") - Sum(e["consensus"], "dropped_range") - Sum(e["consensus"], "rejected");
    lost += Sum(e["consensus"], "dropped_loss");
  }
  ASSERT_GT(arrived, 0U);
  EXPECT_NEAR(static_cast<double>(lost) / static_cast<double>(arrived), 0.3, 0.05);
  std::cout << dds << " at 30 % loss: " << rows << " estimates compared, max difference " << max_diff << " m\n";
}

TEST(ServicesFault, LossyEquivalenceFastDds) { CheckLossyEquivalence("fastdds", 50); }
TEST(ServicesFault, LossyEquivalenceCycloneDds) { CheckLossyEquivalence("cyclonedds", 51); }
TEST(ServicesFault, LossyEquivalenceMixed) { CheckLossyEquivalence("mixed", 52); }

TEST(ServicesFault, EstimatorCrashAndRejoin) {
  // 45 s (900 steps): the restart is spawned at step >= 200 and the world finds the restarted
  // participant 0.1-3.9 s later (back at step 207-486 measured, CI included: ~100 lockstep steps per
  // second), so the last 100 steps come well after its return. Radio range 1 km: after its outage
  // vehicle 2 flies another orbit phase, and with the paper's 60 m it ends out of range of everyone
  // (then it holds its estimate: correct, but not what this test is about).
  const std::vector<std::string> sets{"vehicles=5", "duration_s=45", "metrics.steady_after_s=10", "radio.range_m=1000"};
  LaunchRun run("crash", "cyclonedds", 175, "paper/tracking-eight.toml", sets, {"--lease", "1.0"});
  ClockWatch clock(st::Vendor::kCycloneDds, 175, run.prefix);
  ASSERT_TRUE(clock.WaitStep(100, 40s)) << run.Where();
  const pid_t victim = FindProcess({"swarmtrack-estimator", "--vehicle 2 ", run.prefix});
  ASSERT_GT(victim, 0);
  const std::vector<std::string> argv = Cmdline(victim);
  ASSERT_FALSE(argv.empty());
  // The run folder has the exact command line of every child, for an operator to paste.
  const std::string line = CommandOf(run.dir + "/commands.sh", "estimator-2");
  ASSERT_FALSE(line.empty()) << ReadFile(run.dir + "/commands.sh");
  ASSERT_EQ(kill(victim, SIGKILL), 0);
  // The world drops it after the lease and goes on: the clock keeps advancing.
  ASSERT_TRUE(clock.WaitStep(200, 40s)) << "the run stalled after the crash; " << run.Where();
  const pid_t restarted = Spawn({"/bin/sh", "-c", "exec " + line}, run.dir + "/estimator-2-restarted.log");
  // A process died and was dropped: the run is not a clean one, and launch says so. Without
  // --restart, launch does not restart it (LaunchRestartsCrashedEstimator is the same kill with it).
  EXPECT_EQ(run.Wait(), 1) << run.Where();
  EXPECT_EQ(run.Report().value("process_failures", -1), 1) << run.Where();
  EXPECT_EQ(run.Report().value("restarts", -1), 0) << run.Where();
  EXPECT_EQ(run.Report().value("restart", ""), "never") << run.Where();
  kill(restarted, SIGTERM);  // normally gone already: it acknowledged the stop tick
  WaitExit(restarted);

  const json res = run.Result();
  EXPECT_EQ(res.value("steps", 0), res.value("total_steps", 1));
  EXPECT_EQ(res.value("nan_estimates", 1), 0);
  // The step of estimator-2's last drop and last return, if any.
  auto last_of = [](const json& events) {
    std::optional<std::uint64_t> last;
    for (const auto& d : events) {
      if (d.value("process", "") == "estimator-2") last = std::max(last.value_or(0), d.value("step", std::uint64_t{0}));
    }
    return last;
  };
  const std::optional<std::uint64_t> dropped_at = last_of(res["dropped"]);
  const std::optional<std::uint64_t> rejoined_at = last_of(res["rejoined"]);
  EXPECT_TRUE(dropped_at) << res["dropped"];
  EXPECT_TRUE(rejoined_at) << res["rejoined"];
  // The others kept tracking while it was gone: team error (RMS over the vehicles with an
  // estimate) between the drop (step 100 + 1 s lease) and the restart (step >= 200).
  const json team = res["team_error_m"];
  ASSERT_GE(team.size(), 200U);
  for (std::size_t k = 140; k < 200; ++k) {
    ASSERT_TRUE(team[k].is_number()) << "step " << k;
    EXPECT_LT(team[k].get<double>(), 2.0) << "step " << k;
  }
  // Not dropped again after its last return.
  if (dropped_at && rejoined_at) {
    EXPECT_LE(*dropped_at, *rejoined_at) << res["dropped"];
  }
  // Re-convergence after the rejoin, asserted (it was opt-in, documented as failing): over the last
  // 100 steps every vehicle, the restarted one too, has an estimate and the team tracks as a clean
  // run's does (RMS 0.243 m measured in 3 runs; one vehicle off by 1.9 m gives 1.3 m). The last 100 steps, not the last
  // quarter: a return at step 486 of 600 (a CI run) left the quarter's first steps to the re-convergence.
  const json err = res["vehicle_error_end_m"];
  ASSERT_EQ(err.size(), 5U);
  for (std::size_t v = 0; v < 5; ++v) {
    ASSERT_TRUE(err[v].is_number()) << "vehicle " << v << " has no estimate at the end";
  }
  const json team_end = res["team_error_m"];
  ASSERT_GE(team_end.size(), 500U);
  double sq = 0.0;
  for (std::size_t k = team_end.size() - 100; k < team_end.size(); ++k) {
    ASSERT_TRUE(team_end[k].is_number()) << "step " << k;
    sq += team_end[k].get<double>() * team_end[k].get<double>() / 100.0;
  }
  EXPECT_LT(std::sqrt(sq), 0.3) << "team error over the last 100 steps (estimator-2 back at step "
                                << rejoined_at.value_or(0) << "); " << run.Where();
  const json c = run.Counters("", 2);  // written by the restarted estimator
  EXPECT_GT(c.value("steps", 0), 50);
}

TEST(ServicesFault, LaunchRestartsCrashedEstimator) {
  // The kill of EstimatorCrashAndRejoin under `launch --restart on-failure`: launch's supervisor
  // (the one of `swarmtrack vehicle`) restarts the estimator after its back-off, it rejoins and
  // re-converges, the run completes with exit 0 and the report counts the restart.
  const std::vector<std::string> sets{"vehicles=5", "duration_s=30", "metrics.steady_after_s=10"};
  LaunchRun run("restart", "cyclonedds", 151, "paper/tracking-eight.toml", sets,
                {"--lease", "1.0", "--restart", "on-failure", "--backoff", "0.5"});
  ClockWatch clock(st::Vendor::kCycloneDds, 151, run.prefix);
  ASSERT_TRUE(clock.WaitStep(100, 40s)) << run.Where();
  const pid_t victim = FindProcess({"swarmtrack-estimator", "--vehicle 2 ", run.prefix});
  ASSERT_GT(victim, 0);
  ASSERT_EQ(kill(victim, SIGKILL), 0);
  EXPECT_EQ(run.Wait(), 0) << run.Where();

  const json r = run.Report();
  ASSERT_TRUE(r.is_object()) << run.Where();
  EXPECT_EQ(r.value("restart", ""), "on-failure");
  EXPECT_EQ(r.value("restarts", -1), 1) << r.dump();
  EXPECT_EQ(r["restarted"].value("estimator-2", 0), 1) << r.dump();
  EXPECT_EQ(r.value("crashes", -1), 1) << r.dump();
  EXPECT_EQ(r.value("process_failures", -1), 0) << r.dump();
  const std::string out = ReadFile(run.dir + ".out");
  EXPECT_NE(out.find("estimator-2 (pid " + std::to_string(victim) + ") died: killed by signal KILL; restarting it"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("restarts            1 (estimator-2 1)"), std::string::npos) << out;
  // The supervisor's own record: the second start of estimator-2, headed in its log.
  EXPECT_NE(ReadFile(run.dir + "/estimator-2.log").find("start 2 of estimator-2"), std::string::npos);

  const json res = run.Result();
  EXPECT_EQ(res.value("steps", 0), res.value("total_steps", 1));
  EXPECT_EQ(res.value("nan_estimates", 1), 0);
  // Dropped after the lease or not (a fast restart may answer in time), it is back to the end.
  for (const auto& d : res["dropped"]) {
    bool back = false;
    for (const auto& b : res["rejoined"]) back = back || b.value("process", "") == d.value("process", "?");
    EXPECT_TRUE(back) << d.dump() << " never rejoined";
  }
  const json c = run.Counters("", 2);  // written by the restarted estimator
  EXPECT_GT(c.value("steps", 0), 50);
  // Re-converged: in the last quarter of the run every vehicle tracks as in a clean run (0.21-0.23 m
  // measured), and the restarted one's error is near that of the four that were never killed.
  const json err = res["vehicle_error_end_m"];
  ASSERT_EQ(err.size(), 5U);
  double others = 0.0;
  for (std::size_t v = 0; v < 5; ++v) {
    ASSERT_TRUE(err[v].is_number()) << "vehicle " << v << " has no estimate at the end; " << run.Where();
    EXPECT_LT(err[v].get<double>(), 0.35) << "vehicle " << v << "; " << run.Where();
    if (v != 2) others += err[v].get<double>() / 4.0;
  }
  EXPECT_NEAR(err[2].get<double>(), others, 0.1) << "restarted estimator vs the unkilled ones; " << run.Where();
  std::cout << "restarted estimator-2: end error " << err[2].get<double>() << " m, unkilled mean " << others
            << " m; dropped " << res["dropped"] << ", rejoined " << res["rejoined"] << "\n";
}

TEST(ServicesFault, RendezvousRange) {
  const std::vector<std::string> sets{"duration_s=150", "metrics.steady_after_s=50"};
  LaunchRun run("range", "cyclonedds", 176, "paper/rendezvous-static.toml", sets);
  ASSERT_EQ(run.Wait(), 0) << run.Where();
  const json res = run.Result();
  EXPECT_EQ(res.value("steps", 0), res.value("total_steps", 1));
  std::uint64_t dropped_range = 0;
  std::uint64_t accepted = 0;
  for (int v = 0; v < 5; ++v) {
    const json e = run.Counters("", v);
    ASSERT_TRUE(e.is_object()) << "estimator " << v;
    EXPECT_EQ(e.value("accepted_beyond_range", 1), 0) << "estimator " << v;
    dropped_range += Sum(e["consensus"], "dropped_range");
    accepted += Sum(e["consensus"], "accepted");
  }
  EXPECT_GT(dropped_range, 0U) << "the range filter never had anything to do: the test proves nothing";
  EXPECT_GT(accepted, 0U);
  ASSERT_TRUE(res["max_circle_distance_end_m"].is_number());
  EXPECT_LT(res["max_circle_distance_end_m"].get<double>(), 2.0) << "not every vehicle reached the circle";
}

TEST(ServicesFault, Loss20Percent) {
  const std::vector<std::string> sets{"vehicles=5", "duration_s=20", "metrics.steady_after_s=10", "radio.loss=0.2"};
  LaunchRun run("loss", "fastdds", 177, "paper/tracking-eight.toml", sets);
  ASSERT_EQ(run.Wait(), 0) << run.Where();
  const json res = run.Result();
  EXPECT_EQ(res.value("steps", 0), res.value("total_steps", 1));
  EXPECT_TRUE(res.value("converged", false));
  EXPECT_EQ(res.value("nan_estimates", 1), 0);
  std::uint64_t received = 0;
  std::uint64_t lost = 0;
  for (int v = 0; v < 5; ++v) {
    const json e = run.Counters("", v);
    received += Sum(e["consensus"], "received") - Sum(e["consensus"], "dropped_range");
    lost += Sum(e["consensus"], "dropped_loss");
  }
  ASSERT_GT(received, 0U);
  const double fraction = static_cast<double>(lost) / static_cast<double>(received);
  EXPECT_GT(fraction, 0.15);
  EXPECT_LT(fraction, 0.25);
  // Near the loss-free run (ratio consensus is exact under independent loss): a filter that fell
  // back to the static stage (~0.43 m) fails here. And the loss is keyed by packet, so the run loses
  // exactly what `simulate` loses: the same RMSE as the lossy in-process run.
  std::vector<std::string> clean_sets = sets;
  clean_sets.back() = "radio.loss=0";
  const double clean = ReferenceRmse("paper/tracking-eight.toml", clean_sets, run.dir);
  const double lossy = ReferenceRmse("paper/tracking-eight.toml", sets, run.dir);
  std::cerr << "rmse " << Num(res, "rmse_m") << " m at 20 % loss; in-process: " << lossy << " m lossy, " << clean
            << " m loss-free\n";
  EXPECT_LT(Num(res, "rmse_m"), clean + 0.05) << run.Where();
  EXPECT_NEAR(Num(res, "rmse_m"), lossy, 0.01) << run.Where();
}

// Measures how late this host wakes a thread (timed waits of 5 ms, for as long as it runs). This is a
// measurement of the host, not synchronisation: a real-time run can only be judged on a host that
// schedules its processes in time, and this shared 2-core host is at times loaded far beyond that
// (load average > 100 seen: then every process misses steps, with or without a radio delay).
class SchedulerProbe {
 public:
  SchedulerProbe() : thread_([this] { Run(); }) {}
  ~SchedulerProbe() { Stop(); }
  void Stop() {
    {
      std::lock_guard lock(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
  }
  /// The q-quantile of the lateness, ms.
  double LateMs(double q) {
    Stop();
    if (late_ms_.empty()) return 0.0;
    std::sort(late_ms_.begin(), late_ms_.end());
    return late_ms_[std::min(late_ms_.size() - 1, static_cast<std::size_t>(q * static_cast<double>(late_ms_.size())))];
  }

 private:
  void Run() {
    std::unique_lock lock(mu_);
    while (!stop_) {
      const auto due = std::chrono::steady_clock::now() + 5ms;
      if (cv_.wait_until(lock, due, [&] { return stop_; })) break;
      late_ms_.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - due).count());
    }
  }
  std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::vector<double> late_ms_;
  std::thread thread_;
};

std::string LoadAverage() { return ReadFile("/proc/loadavg"); }

/// CPU seconds (user + system) of the waited-for descendants so far.
/// Every process of the run must have waited rather than spun: a busy wait takes the core it
/// runs on (CPU time close to its wall time), an idle service a few percent of it (2-4 % here at dt 0.05 s).
/// Per process, from the supervisor's wait4 accounting: the sum over 16 processes grows with their
/// number and with the host's contention, one process's share does not.
void ExpectNoProcessSpun(const LaunchRun& run) {
  const json sup = swarmtrack::report::ReadJsonFile(run.dir + "/supervisor.json");
  ASSERT_TRUE(sup.contains("children")) << run.Where();
  double total = 0.0;
  for (const auto& c : sup["children"]) {
    const double cpu = c.value("cpu_s", -1.0);
    const double ran = c.value("ran_s", 0.0);
    ASSERT_GE(cpu, 0.0) << c;
    ASSERT_GT(ran, 0.0) << c;
    total += cpu;
    EXPECT_LT(cpu / ran, 0.5) << c.value("name", "?") << " used " << cpu << " s of CPU in " << ran
                              << " s: it kept a core busy instead of waiting";
  }
  std::cerr << "run: " << total << " s of CPU over " << sup["children"].size() << " processes\n";
}

/// The share of the processes' steps that finished after the next tick (result.json late_steps
/// over processes x steps). A host that cannot keep real time makes them (at load 15-22, 2 % of
/// them gave RMSE 5.1 m in one run, README "Open"); on this host, quiet, there are none.
double LateStepShare(const LaunchRun& run) {
  const json res = run.Result();
  if (!res.contains("late_steps") || !res["late_steps"].is_object()) return 0.0;
  double late = 0.0;
  for (const auto& [name, n] : res["late_steps"].items()) late += n.get<double>();
  // Three processes per vehicle (sensing, estimator, control) each step.
  const double process_steps = 3.0 * res.value("vehicles", 1.0) * std::max(1.0, res.value("total_steps", 1.0));
  return late / process_steps;
}

// Runs a real-time launch and waits for it. No process may spin (checked first, so that the
// overload skip below can never hide a run that overloads the host itself). Then the test is
// skipped (with the figures) when the host could not schedule in time during the run: 5 % of 5 ms
// timed waits woke more than 5 ms late.
#define SWARMTRACK_RUN_REALTIME(run)                                                                            \
  do {                                                                                                          \
    SchedulerProbe probe;                                                                                       \
    ASSERT_EQ((run).Wait(), 0) << (run).Where();                                                                \
    const double late = probe.LateMs(0.95);                                                                     \
    std::cerr << "host: timed-wait lateness p95 " << late << " ms; load " << LoadAverage();                     \
    ExpectNoProcessSpun(run);                                                                                   \
    if (late > 5.0)                                                                                             \
      GTEST_SKIP() << "host overloaded during the real-time run (wake-ups " << late << " ms late at p95, load " \
                   << LoadAverage() << "): not judged";                                                         \
    const double late_share = LateStepShare(run);                                                               \
    if (late_share > 0.01)                                                                                      \
      GTEST_SKIP() << "host could not keep real time: " << 100.0 * late_share                                   \
                   << " % of the processes' steps finished after the next tick (load " << LoadAverage()         \
                   << "): not judged";                                                                          \
  } while (false)

// Real-time runs: the checks shared by both. Returns the launch report.
json CheckRealtimeRun(const LaunchRun& run, double dt_s) {
  const json r = run.Report();
  const json res = run.Result();
  EXPECT_EQ(r.value("mode", ""), "launch-realtime") << run.Where();
  EXPECT_TRUE(res.value("realtime", false)) << run.Where();
  EXPECT_EQ(r.value("process_failures", -1), 0);
  EXPECT_EQ(res.value("steps", 0), res.value("total_steps", 1));
  EXPECT_EQ(res["dropped"].size(), 0U) << res["dropped"];
  EXPECT_EQ(res.value("nan_estimates", 1), 0);
  EXPECT_TRUE(res.value("converged", false)) << "rmse " << res.value("rmse_m", kNaN) << "; " << run.Where();
  // Paced to the wall clock: tick k is published no earlier than k dt after the first, so the run
  // never goes faster than real time (a loaded host may make it slower).
  const double simulated = res.value("simulated_s", 0.0);
  const double wall = res.value("wall_s", 0.0);
  EXPECT_GT(simulated, 0.0);
  EXPECT_LE(simulated / wall, 1.05) << "simulated " << simulated << " s in " << wall << " s of wall time";
  EXPECT_GE(wall, simulated - dt_s);
  EXPECT_LE(r.value("speed_x_realtime", 9.0), 1.05);
  // Every vehicle process ran the run (in real time nobody is dropped; a late step is counted).
  const auto total = res.value("total_steps", 0);
  for (int v = 0; v < 5; ++v) {
    const json e = run.Counters("", v);
    EXPECT_TRUE(e.is_object()) << "estimator " << v << "; " << run.Where();
    EXPECT_GE(2 * e.value("steps", 0), total) << "estimator " << v << " handled fewer than half of the ticks";
  }
  std::cerr << "late steps (finished after the next tick): " << res["late_steps"] << "\n";
  return r;
}

TEST(ServicesFault, RealtimeConverges) {
  const std::vector<std::string> sets{"vehicles=5", "duration_s=12", "metrics.steady_after_s=6"};
  LaunchRun run("realtime", "fastdds", 180, "paper/tracking-eight.toml", sets, {"--realtime"});
  SWARMTRACK_RUN_REALTIME(run);
  const json r = CheckRealtimeRun(run, 0.05);
  ASSERT_FALSE(r["links"].empty());
  for (const auto& l : r["links"]) EXPECT_EQ(l.value("delayed", 1), 0) << l;  // no delay configured
}

TEST(ServicesFault, RealtimeWithRadioDelay) {
  // 4 radio hops per step (states, then 3 consensus exchanges) must fit the estimator's share of a
  // real-time step (0.5 dt): with up to 25.6 ms per hop that needs dt >= ~0.2 s; at dt = 0.05 s most
  // rounds miss their deadline (see README). dt = 0.25 s, 1 s of static WLS before the filter.
  constexpr double kBase = 0.020;
  constexpr double kJitter = 0.005;
  constexpr double kPerM = 1e-5;
  const std::vector<std::string> sets{
      "vehicles=5",           "duration_s=12",      "metrics.steady_after_s=6",   "dt_s=0.25",
      "dkf.approach_steps=4", "radio.delay_s=0.02", "radio.delay_jitter_s=0.005", "radio.delay_per_m_s=1e-5"};
  LaunchRun run("realtime-delay", "fastdds", 181, "paper/tracking-eight.toml", sets, {"--realtime"});
  SWARMTRACK_RUN_REALTIME(run);
  const json r = CheckRealtimeRun(run, 0.25);
  std::size_t consensus_links = 0;
  std::size_t state_links = 0;
  for (const auto& l : r["links"]) {
    const bool own = l.value("sender", -1) == l.value("receiver", -2);
    if (own || l.value("received", 0) == 0) {
      EXPECT_EQ(l.value("delayed", 1), 0) << "the own vehicle's packets cross no radio: " << l;
      continue;
    }
    (l.value("topic", "") == "consensus" ? consensus_links : state_links) += 1;
    EXPECT_GT(l.value("delayed", 0), 0) << l;
    // FIFO per link can add to a drawn delay only while an earlier sample of the link is still held:
    // never beyond the largest drawn one (base + jitter + per metre * distance, distance < 200 m).
    EXPECT_GE(l.value("delay_mean_s", 0.0), kBase) << l;
    EXPECT_LT(l.value("delay_mean_s", 1.0), kBase + kJitter + 200 * kPerM) << l;
    EXPECT_GE(l.value("delay_max_s", 0.0), kBase) << l;
    EXPECT_LT(l.value("delay_max_s", 1.0), kBase + kJitter + 200 * kPerM) << l;
  }
  EXPECT_EQ(consensus_links, 20U) << "every ordered pair of 5 vehicles";
  EXPECT_EQ(state_links, 20U);
}

}  // namespace
}  // namespace swarmtrack
