// `swarmtrack launch` of a videography scenario in lockstep equals `swarmtrack simulate` of it
// exactly: every drone's position and viewpoint at every step (%.17g, byte for byte) and the
// report's per-shot errors, separations, MPC solves, budget cuts and failures, on Fast DDS, Cyclone
// DDS and mixed (planner and world on one vendor, the drones on both). The overlap scenario's first
// 12 s: shot 1 is filmed, the drones fly towards the overlapping shots 2 and 3 with each other's
// predictions in their MPC (the peers' predictions enter every solve from step 1 on).

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "swarmtrack/test_support/support.h"

namespace {

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const char* kSets = " --set mpc.max_iterations=4 --duration 12";

class VideographyLaunch : public ::testing::TestWithParam<std::pair<const char*, int>> {
 protected:
  static void SetUpTestSuite() {
    const std::string src = swarmtrack::test::SourceDir(), bin = swarmtrack::test::BinDir();
    dir_ = swarmtrack::test::MakeTempDir("videography-launch");
    scenario_ = src + "/scenarios/videography/overlap-team.toml";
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
  EXPECT_EQ(dist_csv, sim_csv) << "trajectories differ (" << dds << "): " << tag << ".csv against " << dir_
                               << "/simulate.csv";
  std::ifstream a(dir_ + "/simulate.json"), b(tag + ".json");
  const nlohmann::json sim = nlohmann::json::parse(a), dist = nlohmann::json::parse(b);
  ASSERT_TRUE(dist.at("ok").get<bool>()) << dist.dump(2);
  for (const char* k : {"min_separation_m", "min_obstacle_clearance_m", "mpc_budget_cuts", "mpc_solves", "mpc_failures",
                        "drones", "seed"}) {
    EXPECT_EQ(dist.at(k), sim.at(k)) << k;
  }
  EXPECT_EQ(dist.at("mpc_solves").get<int>(), 2 * 120);
  ASSERT_EQ(dist.at("shots").size(), sim.at("shots").size());
  for (std::size_t i = 0; i < sim.at("shots").size(); ++i) {
    for (const char* k :
         {"shot", "drone", "start_s", "psi_error_deg", "theta_error_deg", "rho_error_m", "occluded_fraction"}) {
      EXPECT_EQ(dist.at("shots")[i].at(k), sim.at("shots")[i].at(k)) << "shots[" << i << "]." << k;
    }
  }
  EXPECT_EQ(dist.at("late_states").get<int>(), 0);
}

INSTANTIATE_TEST_SUITE_P(Vendors, VideographyLaunch,
                         ::testing::Values(std::make_pair("fastdds", 221), std::make_pair("cyclonedds", 222),
                                           std::make_pair("mixed", 223)),
                         [](const auto& p) { return std::string(p.param.first); });

}  // namespace
