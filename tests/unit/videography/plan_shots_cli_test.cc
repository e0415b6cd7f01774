// The `swarmtrack plan-shots` sub-command, run in-process.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "commands.h"

namespace swarmtrack::cli {
namespace {

int RunCli(std::vector<std::string> args) {
  args.insert(args.begin(), "plan-shots");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return RunPlanShots(static_cast<int>(argv.size()), argv.data());
}

std::string Scenario(const char* name) {
  const char* s = std::getenv("SWARMTRACK_SOURCE_DIR");
  return std::string(s != nullptr ? s : ".") + "/scenarios/videography/" + name;
}

TEST(PlanShotsCli, JsonHasExactlyTheListedKeys) {
  const auto dir = std::filesystem::temp_directory_path() / ("plan_shots_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string json = (dir / "p.json").string(), lp = (dir / "p.lp").string();
  ASSERT_EQ(RunCli({Scenario("overlap-team.toml"), "--json", json, "--lp", lp}), 0);
  std::ifstream in(json);
  const nlohmann::json j = nlohmann::json::parse(in);
  std::set<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.insert(it.key());
  EXPECT_EQ(keys, (std::set<std::string>{"scenario", "drones", "shots", "assignment", "objective", "status",
                                         "ilp_variables", "ilp_constraints", "solve_time_s"}));
  EXPECT_EQ(j["status"], "optimal");
  EXPECT_EQ(j["drones"], 2);
  EXPECT_EQ(j["shots"], 4);
  ASSERT_EQ(j["assignment"].size(), 4u);
  double total = 0.0;
  for (const auto& a : j["assignment"]) {
    std::set<std::string> k;
    for (auto it = a.begin(); it != a.end(); ++it) k.insert(it.key());
    EXPECT_EQ(k, (std::set<std::string>{"drone", "shot", "start_s", "end_s", "cost"}));
    total += a["cost"].get<double>();
  }
  EXPECT_NEAR(total, j["objective"].get<double>(), 1e-9);
  EXPECT_TRUE(std::filesystem::exists(lp));
  std::filesystem::remove_all(dir);
}

TEST(PlanShotsCli, InfeasibleAndBadInput) {
  EXPECT_EQ(RunCli({Scenario("overlap-team.toml"), "--set", "drones=1"}), 3);
  EXPECT_EQ(RunCli({Scenario("overlap-team.toml"), "--set", "drones=0"}), 2);
  EXPECT_EQ(RunCli({Scenario("no-such-file.toml")}), 2);
  EXPECT_EQ(RunCli({Scenario("overlap-team.toml"), "--no-such-option"}), 2);
  EXPECT_EQ(RunCli({"--help"}), 0);
}

}  // namespace
}  // namespace swarmtrack::cli
