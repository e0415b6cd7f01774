// `swarmtrack launch --seed S --runs N` (domains 175, 176): N launches, run k with the scenario seed
// S + k, each giving exactly `swarmtrack simulate --seed S+k --runs 1` (the same RMSE), one report
// over the runs; a single launch with --seed S is `simulate --seed S`.

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "swarmtrack/report/report.h"
#include "swarmtrack/test_support/support.h"

namespace swarmtrack {
namespace {

const std::string kSets = " --set vehicles=4 --set duration_s=3 --set metrics.steady_after_s=1";

double SimulateRmse(const std::string& dir, std::uint64_t seed) {
  const std::string json = dir + "/simulate-" + std::to_string(seed) + ".json";
  const auto r = test::RunCommand(test::BinDir() + "/swarmtrack simulate " + test::SourceDir() +
                                  "/scenarios/paper/tracking-eight.toml --quiet --runs 1 --seed " +
                                  std::to_string(seed) + kSets + " --json " + json);
  EXPECT_EQ(r.status, 0) << r.output;
  return report::ReadJsonFile(json).value("rmse_m", std::nan(""));
}

TEST(LaunchRuns, EachRunIsSimulateWithItsSeed) {
  ASSERT_FALSE(test::BinDir().empty());
  const std::string dir = test::MakeTempDir("launch-runs");
  ASSERT_FALSE(dir.empty());
  constexpr std::uint64_t kSeed = 7;
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  const auto r =
      test::RunCommand(test::BinDir() + "/swarmtrack launch " + test::SourceDir() +
                       "/scenarios/paper/tracking-eight.toml --quiet --dds cyclonedds --domain 175 --runs 2 "
                       "--seed " +
                       std::to_string(kSeed) + kSets + " --run-dir " + dir + "/runs --json " + dir + "/launch.json");
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json j = report::ReadJsonFile(dir + "/launch.json");
  ASSERT_TRUE(j.is_object()) << r.output;
  EXPECT_EQ(j.value("runs", 0), 2);
  EXPECT_EQ(j.value("seed", std::uint64_t{0}), kSeed);
  ASSERT_EQ(j["per_run"].size(), 2U);
  const double r0 = j["per_run"][0].value("rmse_m", std::nan(""));
  const double r1 = j["per_run"][1].value("rmse_m", std::nan(""));
  EXPECT_NEAR(r0, SimulateRmse(dir, kSeed), 1e-9) << "run 0 is not simulate --seed " << kSeed;
  EXPECT_NEAR(r1, SimulateRmse(dir, kSeed + 1), 1e-9) << "run 1 is not simulate --seed " << kSeed + 1;
  EXPECT_NE(r0, r1) << "both runs flew the same seed";
  EXPECT_NEAR(j.value("rmse_m", 0.0), 0.5 * (r0 + r1), 1e-12);
}

TEST(LaunchRuns, OneLaunchWithASeedIsSimulateWithIt) {
  const std::string dir = test::MakeTempDir("launch-seed");
  ASSERT_FALSE(dir.empty());
  constexpr std::uint64_t kSeed = 12;
  const auto r =
      test::RunCommand(test::BinDir() + "/swarmtrack launch " + test::SourceDir() +
                       "/scenarios/paper/tracking-eight.toml --quiet --dds fastdds --domain 176 --seed " +
                       std::to_string(kSeed) + kSets + " --run-dir " + dir + "/run --json " + dir + "/launch.json");
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json j = report::ReadJsonFile(dir + "/launch.json");
  EXPECT_EQ(j.value("seed", std::uint64_t{0}), kSeed);
  EXPECT_NEAR(j.value("rmse_m", std::nan("")), SimulateRmse(dir, kSeed), 1e-9);
}

}  // namespace
}  // namespace swarmtrack
