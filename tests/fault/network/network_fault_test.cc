// Network fault tests: a swarm in network namespaces (`swarmtrack netlab`), DDS on real UDP, faults
// applied by the kernel and each proven applied by its nftables counter before its effect is judged.
//   LossSweepLow / High  tracking RMSE under 10 % and 30 % / 50 % random loss against the loss-free
//                        run of the same seed; measured loss = configured (counters); no NaN; no
//                        reliable vehicle state lost; nothing used from beyond the radio range.
//   RadioRangeInNetwork  C_r applied by the kernel, updated every step from the world's positions:
//                        nothing used from beyond C_r (receivers' count), kernel range drops > 0,
//                        and a negative control without rules that must count leaks.
//   BurstCutOneway       burst loss (20 % in bursts of 5), a cut link healed, a one-way link.
//   PartitionHeal        vehicles in halves for 10 s (simulated), then healed: re-agreement time.
//   ProcessFaults        kill -9 of an estimator, SIGSTOP of a control longer than the lease then
//                        SIGCONT, restart of a whole vehicle host: each rejoins (rejoin time).
//   LateJoin             a vehicle host that comes up 30 s after the others.
//   MemoryTenMinutes     10 minutes (simulated): no process's RSS grows after the first minute.
//   MulticastAndServer   the other discovery modes across hosts: SPDP multicast on the bridge
//                        (Cyclone) and the Fast DDS discovery server on the world host.
// HostCommands.* run `swarmtrack world` and `swarmtrack vehicle` on this host's loopback (no root):
// the supervisor restarts a killed estimator and it rejoins.
// Root is needed for the namespaces: without it every Network case is skipped (GTEST_SKIP).

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "swarmtrack/report/report.h"
#include "swarmtrack/test_support/support.h"

namespace {

using nlohmann::json;

using swarmtrack::test::Env;
using swarmtrack::test::ReadFile;
using swarmtrack::test::WaitExit;
// A test killed by ctest's timeout takes netlab with it (netlab then removes its namespaces).
pid_t Spawn(const std::vector<std::string>& argv, const std::string& out) {
  return swarmtrack::test::SpawnTiedToTest(argv, out);
}

bool CanNetAdmin() { return geteuid() == 0; }

/// One netlab run; returns its JSON report (null on failure, with the reason in *where).
struct Netlab {
  std::string name;
  std::string dir;
  int rc = -1;
  json report;
  Netlab(const std::string& case_name, int domain, const std::vector<std::string>& args) : name(case_name) {
    dir = "/tmp/swarmtrack-network-" + case_name + "-" + std::to_string(getpid());
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    // Unique per run: parallel ctest cases and CI runs never share a namespace.
    const std::string prefix =
        Env("SWARMTRACK_NETLAB_NS_PREFIX", "stt") + case_name.substr(0, 2) + std::to_string(getpid() % 100000);
    std::vector<std::string> a{Env("SWARMTRACK_BIN_DIR") + "/swarmtrack",
                               "netlab",
                               Env("SWARMTRACK_SOURCE_DIR") + "/scenarios/paper/tracking-eight.toml",
                               "--ns-prefix",
                               prefix,
                               "--domain",
                               std::to_string(domain),
                               "--run-dir",
                               dir + "/run",
                               "--json",
                               dir + "/report.json"};
    for (const auto& x : args) a.push_back(x);
    rc = WaitExit(Spawn(a, dir + "/netlab.out"));
    report = swarmtrack::report::ReadJsonFile(dir + "/report.json");
    // The namespaces are gone whatever happened.
    const std::string left = ReadFile("/proc/self/mounts");
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator("/run/netns", ec)) {
      EXPECT_NE(e.path().filename().string().rfind(prefix + "-", 0), 0U) << "namespace left behind: " << e.path();
    }
  }
  std::string Where() const { return "see " + dir + "/netlab.out and " + dir + "/run/*/*.log"; }
  double Rmse() const {
    return report.is_object() && report["rmse_m"].is_number() ? report["rmse_m"].get<double>() : std::nan("");
  }
};

/// netlab exits 77 where it cannot create namespaces (root without CAP_NET_ADMIN, e.g. a container).
#define SKIP_IF_NO_NETNS(run) \
  if ((run).rc == 77) GTEST_SKIP() << "netlab could not create network namespaces (CAP_NET_ADMIN)"

/// The checks every run must pass: the whole run, no NaN, nothing from beyond the radio range.
void ExpectSound(const Netlab& r) {
  ASSERT_TRUE(r.report.is_object()) << r.Where();
  EXPECT_EQ(r.rc, 0) << r.Where();
  EXPECT_TRUE(r.report.value("ok", false)) << r.Where();
  EXPECT_EQ(r.report.value("nan_estimates", 1), 0) << r.Where();
  EXPECT_EQ(r.report.value("accepted_beyond_range", 1), 0) << r.Where();
  EXPECT_EQ(r.report.value("fault_errors", 1), 0) << r.Where();
  EXPECT_TRUE(std::isfinite(r.Rmse())) << r.Where();
}

/// Where reliable QoS promises delivery (no process, link or partition fault, only loss the
/// protocol repairs): every vehicle state a sender wrote reached every reader (netlab counts each
/// link against the best-served one; the estimators drain late states before they exit).
void ExpectNothingLost(const Netlab& r) {
  ASSERT_TRUE(r.report.is_object()) << r.Where();
  EXPECT_EQ(r.report.value("reliable_vehicle_state_lost", std::uint64_t{1}), 0U) << r.Where();
  EXPECT_GT(r.report.value("reliable_vehicle_state_received", std::uint64_t{0}), 0U) << r.Where();
}

const std::vector<std::string> kShort{"--set",         "vehicles=5", "--set",
                                      "duration_s=20", "--set",      "metrics.steady_after_s=10"};

const std::vector<std::string> kSmall{"--set",         "vehicles=3", "--set",
                                      "duration_s=20", "--set",      "metrics.steady_after_s=10"};

std::vector<std::string> With(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

void LossSweep(const std::string& tag, int domain, const std::vector<double>& losses) {
  if (!CanNetAdmin()) GTEST_SKIP() << "needs root (CAP_NET_ADMIN) for network namespaces";
  Netlab free(tag + "0", domain, With(kShort, {"--dds", "cyclonedds", "--lease", "1"}));
  SKIP_IF_NO_NETNS(free);
  ExpectSound(free);
  ExpectNothingLost(free);
  EXPECT_EQ(free.report.value("loss_drops", 1), 0);
  EXPECT_GT(free.report.value("radio_packets_in", 0), 1000) << free.Where();
  for (double p : losses) {
    const std::string pct = std::to_string(static_cast<int>(p * 100));
    Netlab lossy(tag + pct, domain + 1,
                 With(kShort, {"--dds", "cyclonedds", "--lease", "1", "--loss", std::to_string(p)}));
    SKIP_IF_NO_NETNS(lossy);
    ExpectSound(lossy);
    // Proven applied: the kernel dropped the configured fraction of the radio packets.
    const double in = lossy.report.value("radio_packets_in", 0.0);
    const double dropped = lossy.report.value("loss_drops", 0.0);
    ASSERT_GT(in, 1000) << lossy.Where();
    EXPECT_NEAR(dropped / in, p, 0.03) << lossy.Where();
    // Reliable QoS repairs the loss: nothing lost (before the estimators drained late states at
    // exit, 0-10 of 10^4 were counted lost: samples still in repair when the stop tick came).
    const double lost = lossy.report.value("reliable_vehicle_state_lost", 1.0);
    const double got = lossy.report.value("reliable_vehicle_state_received", 0.0);
    std::cout << "FIGURE loss " << pct << " % reliable vehicle states lost " << lost << " of " << lost + got << "\n";
    ExpectNothingLost(lossy);
    std::cout << "FIGURE loss " << pct << " % rmse " << lossy.Rmse() << " m (loss-free " << free.Rmse()
              << " m), kernel dropped " << dropped << " of " << in << " radio packets\n";
    EXPECT_LT(lossy.Rmse(), 2.0 * free.Rmse() + 0.2) << "loss " << p << ", " << lossy.Where();
  }
}

TEST(Network, LossSweepLow) { LossSweep("ll", 121, {0.1}); }
TEST(Network, LossSweepHigh) { LossSweep("lh", 123, {0.3, 0.5}); }

// The radio range in the network: netlab's range controller updates nftables every step from the
// world's positions (applied before the step's messages flow), the readers' range filter is off,
// and the receivers count what they used from beyond C_r by the truth of the step. C_r = 45 m on a
// 30 m orbit: neighbours on the circle are ~35 m apart, the others ~57 m, and the random start
// brings links in and out of range.
TEST(Network, RadioRangeInNetwork) {
  if (!CanNetAdmin()) GTEST_SKIP() << "needs root (CAP_NET_ADMIN) for network namespaces";
  const std::vector<std::string> ranged =
      With(kShort, {"--set", "radio.range_m=45", "--dds", "cyclonedds", "--lease", "1", "--radio-range", "network"});
  Netlab r("rr", 139, ranged);
  SKIP_IF_NO_NETNS(r);
  ExpectSound(r);  // includes: messages used from beyond the radio range == 0 (receivers' count)
  ASSERT_TRUE(r.report.is_object());
  const auto& ctl = r.report["range_controller"];
  EXPECT_EQ(ctl.value("steps_applied", 0), r.report["result"].value("total_steps", -1)) << ctl;
  EXPECT_EQ(ctl.value("update_errors", 1), 0) << ctl;
  EXPECT_GT(ctl.value("out_of_range_link_steps", 0), 0) << "no link was ever out of range: the test is void";
  EXPECT_GT(ctl["transitions"].size(), 0U) << ctl;
  // Proven applied: the kernel dropped packets from beyond C_r (the `range` rules' counters).
  EXPECT_GT(r.report.value("range_drops", 0), 0) << r.Where();
  EXPECT_EQ(r.report["beyond_range_used"], (json{{"consensus", 0}, {"states_estimator", 0}, {"states_control", 0}}));
  std::cout << "FIGURE radio range in the network: kernel dropped " << r.report.value("range_drops", 0)
            << " packets from beyond C_r, " << ctl.value("out_of_range_link_steps", 0) << " of "
            << ctl.value("out_of_range_link_steps", 0) + ctl.value("in_range_link_steps", 0)
            << " link-steps out of range, " << ctl["transitions"].size() << " link transitions, rmse " << r.Rmse()
            << " m, messages used from beyond C_r " << r.report.value("accepted_beyond_range", -1) << "\n";
  // Negative control: the same run with the controller installing no rule. Out-of-range packets
  // then reach the receivers, which count those they used: the count above is not blind.
  Netlab dry("rd", 141,
             With(ranged, {"--range-dry-run", "--set", "duration_s=6", "--set", "metrics.steady_after_s=2"}));
  SKIP_IF_NO_NETNS(dry);
  ASSERT_TRUE(dry.report.is_object()) << dry.Where();
  EXPECT_EQ(dry.report.value("range_drops", 1), 0) << dry.Where();
  EXPECT_GT(dry.report.value("accepted_beyond_range", 0), 0) << "leaks went uncounted; " << dry.Where();
  std::cout << "FIGURE negative control (no rules): messages used from beyond C_r "
            << dry.report.value("accepted_beyond_range", 0) << " " << dry.report["beyond_range_used"] << "\n";
}

TEST(Network, BurstCutOneway) {
  if (!CanNetAdmin()) GTEST_SKIP() << "needs root (CAP_NET_ADMIN) for network namespaces";
  Netlab r("bc", 125,
           With(kSmall, {"--dds", "fastdds", "--burst", "5:0.05", "--fault", "100:cut:0-1", "--fault", "160:heal:0-1",
                         "--fault", "200:oneway:1-2", "--fault", "260:heal-all"}));
  SKIP_IF_NO_NETNS(r);
  ExpectSound(r);
  ASSERT_TRUE(r.report.is_object());
  const double in = r.report.value("radio_packets_in", 0.0);
  // Bursts of exactly 5 of every 100 packets: 5 % (the rule counts packets, no randomness).
  EXPECT_NEAR(r.report.value("burst_drops", 0.0) / in, 0.05, 0.005) << r.Where();
  const auto& f = r.report["faults"];
  ASSERT_EQ(f.size(), 4U) << r.Where();
  // Each link fault dropped packets between its application and its heal (counter deltas).
  EXPECT_GT(f[1].value("blocked_drops_during_fault", 0), 0) << f[1];
  EXPECT_GT(f[3].value("blocked_drops_during_fault", 0), 0) << f[3];
  // One way: only vehicle 2 stopped hearing vehicle 1, so only host 2 drops (beyond the cut's drops
  // at hosts 0 and 1, host 2 had none before).
  const auto& by_host = f[3]["blocked_by_host"];
  EXPECT_GT(by_host.value("2", 0), 0) << f[3];
  EXPECT_EQ(by_host.value("1", -1), 0) << f[3];
  EXPECT_EQ(by_host.value("0", -1), 0) << f[3];
}

TEST(Network, PartitionHeal) {
  if (!CanNetAdmin()) GTEST_SKIP() << "needs root (CAP_NET_ADMIN) for network namespaces";
  // 6 vehicles in halves {0,1,2} | {3,4,5} from step 200 to 600: 20 s at dt = 0.05 s, and in wall
  // time longer than Cyclone's 10 s participant lease on any host that runs lockstep at most ~35
  // steps/s (this one: ~30 quiet), so the halves forget each other and must rediscover after the
  // heal. (With 4 vehicles, halves of 2 lost the target during the partition and flew out of each
  // other's radio range: they never re-agreed.)
  Netlab r("ph", 127,
           {"--set", "vehicles=6", "--set", "duration_s=50", "--set", "metrics.steady_after_s=5", "--dds", "cyclonedds",
            "--fault", "200:partition", "--fault", "600:heal-all"});
  SKIP_IF_NO_NETNS(r);
  ExpectSound(r);
  ASSERT_TRUE(r.report.is_object());
  const auto& f = r.report["faults"];
  ASSERT_EQ(f.size(), 2U);
  EXPECT_GT(f[1].value("blocked_drops_during_fault", 0), 0) << "the partition dropped nothing: " << r.Where();
  const std::uint64_t heal = f[1].value("step", 0U);
  const double dt = r.report.value("dt_s", 0.05);
  std::vector<double> spread;
  for (const auto& s : r.report["spread_m"]) spread.push_back(s.is_number() ? s.get<double>() : std::nan(""));
  ASSERT_GT(spread.size(), heal + 40);
  // Agreement: the spread of the estimates back within 1.5x the median before the partition
  // (steps 100-200, after convergence) plus 5 cm, and staying there for 1 s.
  std::vector<double> before(spread.begin() + 100, spread.begin() + 200);
  before.erase(std::remove_if(before.begin(), before.end(), [](double d) { return !std::isfinite(d); }), before.end());
  ASSERT_FALSE(before.empty());
  std::nth_element(before.begin(), before.begin() + static_cast<long>(before.size() / 2), before.end());
  const double threshold = 1.5 * before[before.size() / 2] + 0.05;
  double during = 0;
  for (std::size_t k = 200; k < heal; ++k) during = std::max(during, std::isfinite(spread[k]) ? spread[k] : 0.0);
  std::size_t agreed = spread.size();
  for (std::size_t k = heal; k + 20 < spread.size(); ++k) {
    bool all = true;
    for (std::size_t m = k; m < k + 20 && all; ++m) all = std::isfinite(spread[m]) && spread[m] <= threshold;
    if (all) {
      agreed = k;
      break;
    }
  }
  // In wall time the partition lasts as long as the host takes for 200 lockstep steps: 6-7 s on a
  // quiet host, longer than Cyclone's 10 s participant lease under load (the peers are then
  // forgotten and must be rediscovered after the heal: transport.cc, SPDPInterval).
  const double partition_wall_s = f[1].value("wall_s", 0.0) - f[0].value("wall_s", 0.0);
  ASSERT_LT(agreed, spread.size()) << "never re-agreed (threshold " << threshold << " m, partition "
                                   << partition_wall_s << " s of wall time); " << r.Where();
  const double reagree_s = static_cast<double>(agreed - heal) * dt;
  std::cout << "FIGURE partition 20 s: re-agreement " << reagree_s << " s after the heal (spread threshold "
            << threshold << " m, max spread during the partition " << during << " m, partition "
            << partition_wall_s << " s of wall time)\n";
  // Measured (partition 12-14 s of wall time, so every lease expired): 8.6 s with Cyclone
  // announcing every second, 14.05 s with its default (every 8 s; SWARMTRACK_CYCLONE_CONFIG with
  // SPDPInterval 8s): the bound fails if the halves wait for the default announcement again.
  EXPECT_LE(reagree_s, 12.0);
}

TEST(Network, ProcessFaults) {
  if (!CanNetAdmin()) GTEST_SKIP() << "needs root (CAP_NET_ADMIN) for network namespaces";
  Netlab r("pf", 129,
           {"--set", "vehicles=3", "--set", "duration_s=40", "--set", "metrics.steady_after_s=5", "--dds", "fastdds",
            "--lease", "2", "--fault", "100:kill:1:estimator", "--fault", "300:stop:2:control:5", "--fault",
            "500:restart:0"});
  SKIP_IF_NO_NETNS(r);
  ExpectSound(r);
  ASSERT_TRUE(r.report.is_object());
  const auto& res = r.report["result"];
  // Each fault's process was dropped by the world and came back, after its fault.
  auto rejoin_step = [&](const std::string& who, std::uint64_t after) -> long {
    for (const auto& b : res["rejoined"]) {
      if (b.value("process", "") == who && b.value("step", 0U) >= after) return b.value("step", 0L);
    }
    return -1;
  };
  const auto& f = r.report["faults"];
  ASSERT_EQ(f.size(), 3U);
  const double dt = r.report.value("dt_s", 0.05);
  const long kill_at = f[0].value("step", 0L), stop_at = f[1].value("step", 0L), restart_at = f[2].value("step", 0L);
  const long kill_back = rejoin_step("estimator-1", static_cast<std::uint64_t>(kill_at));
  const long stop_back = rejoin_step("control-2", static_cast<std::uint64_t>(stop_at));
  EXPECT_GT(kill_back, 0) << res["rejoined"] << r.Where();
  EXPECT_GT(stop_back, 0) << res["rejoined"] << r.Where();
  // The stopped control was dropped (the stop outlasted the lease) before it came back.
  bool stop_dropped = false;
  for (const auto& d : res["dropped"]) {
    stop_dropped = stop_dropped || (d.value("process", "") == "control-2" && d.value("step", 0L) >= stop_at);
  }
  EXPECT_TRUE(stop_dropped) << res["dropped"];
  // The supervisor restarted the killed estimator (a second start).
  EXPECT_EQ(r.report["per_vehicle"][1].value("estimator_starts", 0), 2) << r.Where();
  // The vehicle host was really restarted (netlab's supervisor started it twice) and its processes
  // answer the world again: rejoin = the last step at which one of them came back (the fault's own
  // step if the new instance answered before the lease ran out, none dropped).
  const json hosts = swarmtrack::report::ReadJsonFile(r.dir + "/run/supervisor.json");
  int host_starts = 0;
  for (const auto& c : hosts["children"]) {
    if (c.value("name", "") == "vehicle-0") host_starts = c.value("starts", 0);
  }
  EXPECT_EQ(host_starts, 2) << hosts;
  long restart_back = restart_at;
  for (const auto& b : res["rejoined"]) {
    const std::string who = b.value("process", "");
    if (who.size() > 2 && who.substr(who.size() - 2) == "-0" && b.value("step", 0L) >= restart_at) {
      restart_back = std::max(restart_back, b.value("step", 0L));
    }
  }
  // After the rejoin vehicle 0 answers every step: its estimate is in the world's record to the end.
  std::ifstream csv(r.dir + "/run/world/estimates.csv");
  std::string line;
  std::getline(csv, line);
  long last0 = -1;
  while (std::getline(csv, line)) {
    if (line.find(",0,1,") != std::string::npos) last0 = std::max(last0, std::stol(line.substr(0, line.find(','))));
  }
  EXPECT_EQ(last0 + 1, res.value("steps", 0L)) << "vehicle 0 stopped estimating after its restart; " << r.Where();
  // Wall time of a step from the progress timeline (20-step resolution).
  auto wall_of = [&](long step) {
    double w = 0;
    for (const auto& t : r.report["timeline"]) {
      if (t[1].get<long>() <= step) w = t[0].get<double>();
    }
    return w;
  };
  std::cout << "FIGURE rejoin (simulated s / wall s): killed estimator "
            << static_cast<double>(kill_back - kill_at) * dt << " / " << wall_of(kill_back) - f[0].value("wall_s", 0.0)
            << ", stopped control (5 s stop) " << static_cast<double>(stop_back - stop_at) * dt << " / "
            << wall_of(stop_back) - f[1].value("wall_s", 0.0) << ", restarted vehicle host "
            << static_cast<double>(restart_back - restart_at) * dt << " / "
            << wall_of(restart_back) - f[2].value("wall_s", 0.0) << "\n";
  EXPECT_LE(static_cast<double>(kill_back - kill_at) * dt, 10.0);
  EXPECT_LE(static_cast<double>(restart_back - restart_at) * dt, 10.0);
}

TEST(Network, LateJoin) {
  if (!CanNetAdmin()) GTEST_SKIP() << "needs root (CAP_NET_ADMIN) for network namespaces";
  Netlab r("lj", 131, With(kShort, {"--dds", "cyclonedds", "--late", "2:30", "--discovery-timeout", "90"}));
  SKIP_IF_NO_NETNS(r);
  ExpectSound(r);
  ASSERT_TRUE(r.report.is_object());
  EXPECT_EQ(r.report["result"]["dropped"].size(), 0U) << r.Where();
  // The late host's processes took part in the whole run (the world waited for them), and lost nothing.
  EXPECT_EQ(r.report["per_vehicle"][2].value("estimator_starts", 0), 1);
  ExpectNothingLost(r);
}

TEST(Network, MulticastAndServer) {
  if (!CanNetAdmin()) GTEST_SKIP() << "needs root (CAP_NET_ADMIN) for network namespaces";
  Netlab m("mc", 133, With(kShort, {"--dds", "cyclonedds", "--discovery", "multicast"}));
  SKIP_IF_NO_NETNS(m);
  ExpectSound(m);
  ExpectNothingLost(m);
  Netlab s("sv", 135, With(kShort, {"--dds", "fastdds", "--discovery", "server"}));
  SKIP_IF_NO_NETNS(s);
  ExpectSound(s);
  ExpectNothingLost(s);
}

// The memory of each process over a 10-minute (simulated) run: netlab samples VmRSS of every
// process in the lab's namespaces at the world's progress steps. After the first minute (discovery
// done, DDS pools and history buffers filled) what may still grow is known and small: the
// estimator's two latency reservoirs (capped at 16384 samples: < 0.3 MB), the world's per-step
// series for the report, and allocator/DDS pool drift (measured 2026-12-22 at load ~15: +1.2 to
// +1.3 MB in sensing and control, +1.7 to +3.0 MB in the estimators, +2.4 MB in the world; not
// monotone). Bounds below; nothing lost either (a 12000-step loss-free run).
TEST(Network, MemoryTenMinutes) {
  if (!CanNetAdmin()) GTEST_SKIP() << "needs root (CAP_NET_ADMIN) for network namespaces";
  // A leak of one packet's worth (~300 B) per consensus round would be ~10 MB over this run; the
  // allocator's drift measured here is 1.2-3.0 MB (an estimator's round-latency samples included).
  constexpr std::int64_t kMaxGrowthKb = 4096;
  Netlab r("mm", 229, {"--dds", "cyclonedds", "--set", "vehicles=5", "--set", "duration_s=600"});
  SKIP_IF_NO_NETNS(r);
  ExpectSound(r);
  ExpectNothingLost(r);
  ASSERT_TRUE(r.report.is_object());
  const json& m = r.report["memory"];
  ASSERT_TRUE(m.is_object()) << r.Where();
  // The sampler saw the world and every vehicle's sensing, estimator and control the whole run.
  std::map<std::string, int> whole;
  for (const auto& p : m["processes"]) {
    if (p.value("whole_run", false)) ++whole[p.value("host", "")];
  }
  EXPECT_GE(whole["w"], 1) << m.dump(1);
  for (int i = 0; i < 5; ++i) EXPECT_GE(whole["v" + std::to_string(i)], 3) << "vehicle " << i << ": " << m.dump(1);
  for (const auto& p : m["processes"]) {
    if (!p.value("whole_run", false)) continue;
    std::cout << p.value("host", "") << "/" << p.value("name", "") << ": baseline " << p.value("baseline_kb", 0)
              << " kB, last " << p.value("last_kb", 0) << " kB, peak " << p.value("hwm_kb", 0) << " kB, growth "
              << p.value("growth_kb", 0) << " kB, per minute " << p["series_kb"].dump() << "\n";
    // The world keeps the run report's per-step series by design (each vehicle's squared error and
    // the team error, ~(n + 4) doubles a step for 12000 steps, up to twice that in vector capacity:
    // ~1.7 MB), allowed on top. Every process drifts ~1.3-2.2 MB over the 9 minutes and sometimes
    // shrinks again (the allocator, not a monotone leak: measured 2026-12-22).
    const bool world = p.value("host", "") == "w" && p.value("name", "") != "swarmtrack";
    EXPECT_LE(p.value("growth_kb", std::int64_t{0}), kMaxGrowthKb + (world ? 2048 : 0))
        << p.value("host", "") << "/" << p.value("name", "") << " grew after step " << m.value("baseline_step", 0)
        << ": " << r.Where();
  }
  std::cout << "largest growth " << m.value("growth_max_kb", 0) << " kB (" << m.value("growth_max_process", "")
            << ")\n";
}

// --- no root: the host commands on this host's loopback -------------------------------------

TEST(HostCommands, WorldAndVehiclesSupervisedWithRestart) {
  const std::string dir = "/tmp/swarmtrack-hostcmd-" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string bin = Env("SWARMTRACK_BIN_DIR");
  const std::string scenario = Env("SWARMTRACK_SOURCE_DIR") + "/scenarios/paper/tracking-eight.toml";
  const std::string prefix = "hostcmd" + std::to_string(getpid()) + "/";
  auto common = [&](const std::string& host) {
    return std::vector<std::string>{scenario,
                                    "--dds",
                                    "cyclonedds",
                                    "--domain",
                                    "137",
                                    "--prefix",
                                    prefix,
                                    "--run-dir",
                                    dir + "/" + host,
                                    "--set",
                                    "vehicles=3",
                                    "--set",
                                    "duration_s=30",
                                    "--set",
                                    "metrics.steady_after_s=5",
                                    "--lease",
                                    "1.5",
                                    "--backoff",
                                    "0.2"};
  };
  // Vehicles first, the world last: any order works.
  std::vector<pid_t> vehicles;
  for (int i = 0; i < 3; ++i) {
    auto a = common("vehicle-" + std::to_string(i));
    a.insert(a.begin(), {bin + "/swarmtrack", "vehicle"});
    a.push_back("--id");
    a.push_back(std::to_string(i));
    vehicles.push_back(Spawn(a, dir + "/vehicle-" + std::to_string(i) + ".out"));
  }
  auto w = common("world");
  w.insert(w.begin(), {bin + "/swarmtrack", "world"});
  const pid_t world = Spawn(w, dir + "/world.out");
  // Kill estimator 1 once the run is under way (the world's progress file passes step 100).
  const std::string sup_json = dir + "/vehicle-1/supervisor.json";
  pid_t victim = -1;
  for (int tries = 0; tries < 1200 && victim < 0; ++tries) {
    std::ifstream p(dir + "/world/progress");
    std::uint64_t done = 0;
    if (p >> done && done >= 100) {
      const json s = swarmtrack::report::ReadJsonFile(sup_json);
      for (const auto& c : s["children"]) {
        if (c.value("name", "") == "estimator-1") victim = c.value("pid", -1);
      }
    }
    if (waitpid(world, nullptr, WNOHANG) != 0) break;
    usleep(100'000);  // polling a progress file the world rewrites every 20 steps
  }
  ASSERT_GT(victim, 0) << "the run never reached step 100; see " << dir;
  ASSERT_EQ(kill(victim, SIGKILL), 0);
  EXPECT_EQ(WaitExit(world), 0) << "see " << dir;
  for (pid_t v : vehicles) EXPECT_EQ(WaitExit(v), 0) << "see " << dir;
  const json res = swarmtrack::report::ReadJsonFile(dir + "/world/result.json");
  EXPECT_EQ(res.value("steps", 0), res.value("total_steps", 1));
  // The restarted estimator took part again: either the world dropped it (the restart outlasted the
  // lease) and it rejoined, or the new instance answered before the lease ran out (not dropped).
  bool dropped = false, back = false;
  for (const auto& d : res["dropped"]) dropped = dropped || d.value("process", "") == "estimator-1";
  for (const auto& b : res["rejoined"]) back = back || b.value("process", "") == "estimator-1";
  EXPECT_EQ(dropped, back) << res["dropped"] << res["rejoined"];
  // ... and estimated to the end: the world has its estimate of the last step.
  const std::string last = ",1,1,";
  std::ifstream csv(dir + "/world/estimates.csv");
  std::string line;
  long last1 = -1;
  while (std::getline(csv, line)) {
    if (line.find(last) != std::string::npos) last1 = std::max(last1, std::stol(line.substr(0, line.find(','))));
  }
  EXPECT_EQ(last1 + 1, res.value("steps", 0L));
  const json s = swarmtrack::report::ReadJsonFile(sup_json);
  for (const auto& c : s["children"]) {
    if (c.value("name", "") == "estimator-1") {
      EXPECT_EQ(c.value("starts", 0), 2);
    }
  }
  // The exact command lines are in each host's run directory.
  EXPECT_NE(ReadFile(dir + "/vehicle-1/commands.sh").find("swarmtrack-estimator --vehicle 1"), std::string::npos);
  EXPECT_NE(ReadFile(dir + "/vehicle-1/estimator-1.log").find("start 2 of estimator-1"), std::string::npos);
}

}  // namespace

namespace {

// --- docker-compose: the generated file is valid ---------------------------------------------

TEST(Compose, GeneratedFileValidates) {
  const std::string dir = "/tmp/swarmtrack-compose-" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string bin = Env("SWARMTRACK_BIN_DIR");
  const std::string scenario = Env("SWARMTRACK_SOURCE_DIR") + "/scenarios/paper/tracking-eight.toml";
  for (const std::string dds : {"fastdds", "mixed"}) {
    const std::string file = dir + "/swarm-" + dds + ".yml";
    ASSERT_EQ(WaitExit(Spawn({bin + "/swarmtrack", "compose", "--vehicles", "4", scenario, "--dds", dds}, file)), 0)
        << ReadFile(file);
    const std::string yml = ReadFile(file);
    for (const char* want : {"  world:", "  vehicle-0:", "  vehicle-3:", "\"vehicle\"", "\"--id\", \"3\"",
                             "ipv4_address: 10.77.0.14", "\"--peers\", \"10.77.0.10,10.77.0.11,10.77.0.12,10.77.0.13\"",
                             "run:/var/lib/swarmtrack/run", "\"vehicles=4\""}) {
      EXPECT_NE(yml.find(want), std::string::npos) << want << " missing in\n" << yml;
    }
    if (dds == "mixed") {
      EXPECT_NE(yml.find("\"cyclonedds\""), std::string::npos);
    }
    if (access("/usr/bin/docker-compose", X_OK) != 0) GTEST_SKIP() << "docker-compose not installed";
    const std::string out = dir + "/config-" + dds + ".out";
    EXPECT_EQ(WaitExit(Spawn({"/usr/bin/docker-compose", "-f", file, "config"}, out)), 0) << ReadFile(out);
    // docker-compose's normalised view has every service and the volume.
    const std::string cfg = ReadFile(out);
    EXPECT_NE(cfg.find("vehicle-3:"), std::string::npos) << cfg;
    EXPECT_NE(cfg.find("ipv4_address: 10.77.0.14"), std::string::npos) << cfg;
  }
  // Bad input is named.
  const std::string bad = dir + "/bad.out";
  EXPECT_EQ(
      WaitExit(Spawn({bin + "/swarmtrack", "compose", "--vehicles", "4", scenario, "--subnet", "10.0.0.0/16"}, bad)),
      2);
  EXPECT_NE(ReadFile(bad).find("--subnet"), std::string::npos) << ReadFile(bad);
}

}  // namespace
