// `swarmtrack launch` on a flying-chameleons scenario: the two services over DDS give the same
// time-averaged index as the in-process vehicle model with the same seed.

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "swarmtrack/chameleon/vehicle_model.h"

namespace swarmtrack::chameleon {
namespace {

TEST(ChameleonLaunch, MatchesTheInProcessRun) {
  const char* src = std::getenv("SWARMTRACK_SOURCE_DIR");
  const char* bin = std::getenv("SWARMTRACK_BIN_DIR");
  ASSERT_NE(src, nullptr);
  ASSERT_NE(bin, nullptr);
  const std::string scenario = std::string(src) + "/scenarios/chameleon/experiment1.toml";
  const std::string json = std::string(::testing::TempDir()) + "/chameleon_launch.json";
  const std::string cmd = std::string(bin) + "/swarmtrack launch " + scenario + " --domain 164 --quiet --json " + json +
                          " > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(json);
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_TRUE(j.at("ok").get<bool>());

  ChameleonScenario sc;
  std::string why;
  ASSERT_TRUE(LoadChameleonScenario(scenario, &sc, &why)) << why;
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
