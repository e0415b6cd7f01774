// A large swarm comes up and runs to the end under `swarmtrack launch`: 30 vehicles (91 processes)
// on Cyclone DDS (unicast discovery, above the default participant limit, so the scale-tuned Cyclone
// settings apply) and on Fast DDS (which `launch` then runs through a discovery server:
// services/discovery); every process ready, every step done, none dropped or dead.
// Not tested here (common/transport/QOS.md, "Scale"): 50 vehicles (2.5-3.5 min each on a 2-core
// host) and mixed swarms at 30.

#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "swarmtrack/report/report.h"
#include "swarmtrack/test_support/support.h"

namespace {

using swarmtrack::test::Env;

constexpr int kVehicles = 30;

void CheckLaunch(const std::string& dds, int domain, const std::string& discovery) {
  const std::string src = Env("SWARMTRACK_SOURCE_DIR");
  const std::string bin = Env("SWARMTRACK_BIN_DIR");
  ASSERT_FALSE(src.empty());
  ASSERT_FALSE(bin.empty());
  const std::string run_dir = "/tmp/swarmtrack-scale-" + dds + "-" + std::to_string(::getpid());
  std::filesystem::remove_all(run_dir);
  const std::string cmd = bin + "/swarmtrack launch " + src + "/scenarios/paper/tracking-eight.toml --quiet --dds " +
                          dds + " --domain " + std::to_string(domain) + " --run-dir " + run_dir + " --json " +
                          run_dir + "/report.json --set vehicles=" + std::to_string(kVehicles) +
                          " --set duration_s=1 --set metrics.steady_after_s=0.5 > " + run_dir + ".out 2>&1";
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = std::system(cmd.c_str());
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(rc, 0) << cmd << "\n(see " << run_dir << ".out and " << run_dir << "/world.log)";
  const nlohmann::json result = swarmtrack::report::ReadJsonFile(run_dir + "/result.json");
  const nlohmann::json report = swarmtrack::report::ReadJsonFile(run_dir + "/report.json");
  ASSERT_TRUE(result.is_object()) << run_dir << "/result.json";
  ASSERT_TRUE(report.is_object()) << run_dir << "/report.json";
  EXPECT_EQ(result.value("vehicles", 0), kVehicles);
  EXPECT_EQ(result.value("total_steps", 0), 20);
  EXPECT_EQ(result.value("steps", 0), result.value("total_steps", -1));
  EXPECT_TRUE(result.value("dropped", nlohmann::json::array()).empty()) << result["dropped"].dump();
  EXPECT_EQ(report.value("process_failures", -1), 0);
  EXPECT_EQ(report.value("discovery", std::string()), discovery) << "launch chose another discovery mode";
  // Every vehicle's estimator answered: one estimate row per vehicle and step.
  std::ifstream est(run_dir + "/estimates.csv");
  std::size_t rows = 0;
  for (std::string line; std::getline(est, line);) ++rows;
  EXPECT_EQ(rows, 1U + 20U * kVehicles);
  std::cout << dds << " " << kVehicles << " vehicles: discovery " << result.value("discovery_s", 0.0)
            << " s, lockstep " << result.value("wall_s", 0.0) << " s for " << result.value("steps", 0)
            << " steps, launch " << wall_s << " s\n";
  if (!::testing::Test::HasFailure()) {
    std::filesystem::remove_all(run_dir);
    std::filesystem::remove(run_dir + ".out");
  }
}

TEST(LaunchScale, CycloneDds) { CheckLaunch("cyclonedds", 198, "unicast"); }
TEST(LaunchScale, FastDdsThroughADiscoveryServer) { CheckLaunch("fastdds", 199, "server"); }

}  // namespace
