// `swarmtrack launch` of a videography scenario in lockstep equals `swarmtrack simulate` of it
// exactly: every drone's position and viewpoint at every step (%.17g, byte for byte) and the
// report's per-shot errors, separations, MPC solves, budget cuts and failures, on Fast DDS, Cyclone
// DDS and mixed (planner and world on one vendor, the drones on both; each drone two processes, its
// sensing and its control). The converging scenario's first 10 s (100 steps): each drone films a
// shot (0-3 s), flies the reference path to its next shot (3-7 s) and films that one, which both
// drones film from the same viewpoint, so the peers' predictions (in every solve from step 1 on)
// are what keeps them apart.

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "swarmtrack/test_support/support.h"

namespace {

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const char* kSets = " --set mpc.max_iterations=4 --duration 10";

// Per drone, the shot column of the trace (0: between shots) in step order.
std::map<int, std::vector<int>> ShotsOf(const std::string& csv) {
  std::map<int, std::vector<int>> out;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) f.push_back(c);
    if (f.size() == 9) out[std::stoi(f[1])].push_back(std::stoi(f[8]));
  }
  return out;
}

class VideographyLaunch : public ::testing::TestWithParam<std::pair<const char*, int>> {
 protected:
  static void SetUpTestSuite() {
    const std::string src = swarmtrack::test::SourceDir(), bin = swarmtrack::test::BinDir();
    dir_ = swarmtrack::test::MakeTempDir("videography-launch");
    scenario_ = src + "/tests/integration/videography/converging-shots.toml";
    const std::string cmd = bin + "/swarmtrack simulate " + scenario_ + kSets + " --quiet --json " + dir_ +
                            "/simulate.json --trace " + dir_ + "/simulate.csv > " + dir_ + "/simulate.log 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd << "\n" << Slurp(dir_ + "/simulate.log");
  }
  static std::string dir_, scenario_;
};
std::string VideographyLaunch::dir_, VideographyLaunch::scenario_;

TEST_P(VideographyLaunch, LockstepEqualsTheInProcessRunExactly) {
  const auto [dds, domain] = GetParam();
  const std::string bin = swarmtrack::test::BinDir();
  const std::string tag = dir_ + "/" + dds;
  const std::string cmd = bin + "/swarmtrack launch " + scenario_ + kSets + " --dds " + dds + " --domain " +
                          std::to_string(domain) + " --run-dir " + tag + "-run --json " + tag + ".json --trace " + tag +
                          ".csv > " + tag + ".log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd << "\n" << Slurp(tag + ".log");
  const std::string sim_csv = Slurp(dir_ + "/simulate.csv");
  const std::string dist_csv = Slurp(tag + ".csv");
  ASSERT_GT(std::count(sim_csv.begin(), sim_csv.end(), '\n'), 200) << "the in-process trace is too short";
  // What is compared covers filming and a transition: every drone films a shot, leaves it and
  // films another one (else the comparison would be of hovering).
  const auto shots = ShotsOf(sim_csv);
  ASSERT_EQ(shots.size(), 2u);
  for (const auto& [drone, seq] : shots) {
    std::vector<int> legs;  // the distinct runs of the shot column
    for (int v : seq) {
      if (legs.empty() || legs.back() != v) legs.push_back(v);
    }
    ASSERT_GE(legs.size(), 3u) << "drone " << drone;
    EXPECT_GT(legs[0], 0) << "drone " << drone << " does not film from the start";
    EXPECT_EQ(legs[1], 0) << "drone " << drone << " has no transition";
    EXPECT_GT(legs[2], 0) << "drone " << drone << " does not reach its second shot";
    EXPECT_NE(legs[2], legs[0]) << "drone " << drone;
  }
  EXPECT_EQ(dist_csv, sim_csv) << "trajectories differ (" << dds << "): " << tag << ".csv against " << dir_
                               << "/simulate.csv";
  std::ifstream a(dir_ + "/simulate.json"), b(tag + ".json");
  const nlohmann::json sim = nlohmann::json::parse(a), dist = nlohmann::json::parse(b);
  ASSERT_TRUE(dist.at("ok").get<bool>()) << dist.dump(2);
  for (const char* k : {"min_separation_m", "min_obstacle_clearance_m", "mpc_budget_cuts", "mpc_solves", "mpc_failures",
                        "drones", "seed"}) {
    EXPECT_EQ(dist.at(k), sim.at(k)) << k;
  }
  EXPECT_EQ(dist.at("mpc_solves").get<int>(), 2 * 100);
  ASSERT_EQ(dist.at("shots").size(), sim.at("shots").size());
  for (std::size_t i = 0; i < sim.at("shots").size(); ++i) {
    for (const char* k :
         {"shot", "drone", "start_s", "psi_error_deg", "theta_error_deg", "rho_error_m", "occluded_fraction"}) {
      EXPECT_EQ(dist.at("shots")[i].at(k), sim.at("shots")[i].at(k)) << "shots[" << i << "]." << k;
    }
    EXPECT_GT(sim.at("shots")[i].at("rho_error_m").get<double>(), 0.0) << "shots[" << i << "] was not flown";
  }
  EXPECT_EQ(dist.at("late_states").get<int>(), 0);
}

INSTANTIATE_TEST_SUITE_P(Vendors, VideographyLaunch,
                         ::testing::Values(std::make_pair("fastdds", 221), std::make_pair("cyclonedds", 222),
                                           std::make_pair("mixed", 223)),
                         [](const auto& p) { return std::string(p.param.first); });

// launch --runs K flies K distributed trials one after the other, trial k driving lap k as
// simulate --runs K's run k+1 does, and reports over them with simulate's keys and values (all
// but the wall-clock ones): the per-shot means and stds over trials included. Two 3 s trials on
// Fast DDS (domain 229).
TEST(VideographyLaunchRuns, TwoTrialsReportWhatSimulateRunsTwoReports) {
  const std::string src = swarmtrack::test::SourceDir(), bin = swarmtrack::test::BinDir();
  const std::string dir = swarmtrack::test::MakeTempDir("videography-launch-runs");
  const std::string scenario = src + "/tests/integration/videography/converging-shots.toml";
  const std::string sets = " --set mpc.max_iterations=4 --duration 3 --runs 2";  // shots 1 and 2 filmed
  const std::string sim = bin + "/swarmtrack simulate " + scenario + sets + " --quiet --json " + dir +
                          "/simulate.json > " + dir + "/simulate.log 2>&1";
  ASSERT_EQ(std::system(sim.c_str()), 0) << sim << "\n" << Slurp(dir + "/simulate.log");
  const std::string launch = bin + "/swarmtrack launch " + scenario + sets + " --dds fastdds --domain 229 --run-dir " +
                             dir + "/run --json " + dir + "/launch.json > " + dir + "/launch.log 2>&1";
  ASSERT_EQ(std::system(launch.c_str()), 0) << launch << "\n" << Slurp(dir + "/launch.log");
  std::ifstream a(dir + "/simulate.json"), b(dir + "/launch.json");
  const nlohmann::json s = nlohmann::json::parse(a), l = nlohmann::json::parse(b);
  ASSERT_TRUE(l.at("ok").get<bool>()) << l.dump(2);
  EXPECT_EQ(l.at("runs").get<int>(), 2);
  ASSERT_EQ(l.at("trials").size(), 2u);
  EXPECT_EQ(l.at("late_states").get<int>(), 0);
  // Each trial drove its own lap: the second trial's car is not the first's, so the per-shot stds
  // over trials are not all zero (else this would not show that trial k flies lap k).
  double stds = 0.0;
  for (const auto& o : s.at("shots")) stds += o.at("psi_error_deg_std").get<double>();
  EXPECT_GT(stds, 0.0) << "simulate --runs 2 gave equal runs: the comparison shows nothing";
  const std::set<std::string> wall = {"mpc_solve_ms_median", "mpc_solve_ms_max", "mpc_solve_cpu_ms_median",
                                      "speed_x_realtime", "mode"};
  for (const auto& [k, v] : s.items()) {
    ASSERT_TRUE(l.contains(k)) << "launch --runs lacks simulate's key " << k;
    if (wall.count(k) == 0) {
      EXPECT_EQ(l.at(k), v) << k;
    }
  }
}

}  // namespace
