// `swarmtrack launch` on a flying-chameleons scenario: the two services over DDS give the same
// time-averaged index as the in-process vehicle model with the same seed.

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "swarmtrack/chameleon/vehicle_model.h"
#include "swarmtrack/test_support/support.h"

namespace swarmtrack::chameleon {
namespace {

TEST(ChameleonLaunch, MatchesTheInProcessRun) {
  const std::string src = test::SourceDir();
  const std::string bin = test::BinDir();
  ASSERT_FALSE(src.empty());
  ASSERT_FALSE(bin.empty());
  const std::string scenario = src + "/scenarios/chameleon/experiment1.toml";
  const std::string dir = test::MakeTempDir("chameleon-launch");
  ASSERT_FALSE(dir.empty());
  const std::string json = dir + "/chameleon_launch.json";
  const std::string cmd = bin + "/swarmtrack launch " + scenario + " --domain 164 --quiet --json " + json +
                          " > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(json);
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_TRUE(j.at("ok").get<bool>());

  auto loaded = LoadChameleonScenario(scenario);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  ChameleonScenario sc = std::move(loaded).value();
  const auto records = RunInProcess(sc, j.at("steps").get<int>());
  double mean = 0.0;
  double max = 0.0;
  for (const auto& r : records) {
    mean += r.truth_metrics.mean_j;
    max += r.truth_metrics.max_j;
  }
  mean /= static_cast<double>(records.size());
  max /= static_cast<double>(records.size());
  EXPECT_NEAR(j.at("mean_j").get<double>(), mean, 1e-6 * mean);
  EXPECT_NEAR(j.at("max_j").get<double>(), max, 1e-6 * max);
}

}  // namespace
}  // namespace swarmtrack::chameleon
