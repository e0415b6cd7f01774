// Runs the `swarmtrack position` sub-command in-process.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.h"

namespace {

struct CliRun {
  int code;
  std::string out, err;
};

CliRun Position(const std::vector<std::string>& args) {
  std::vector<std::string> all;
  all.reserve(args.size() + 1);
  all.emplace_back("position");
  for (const auto& a : args) all.push_back(a);
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  const int code = swarmtrack::cli::RunPosition(static_cast<int>(argv.size()), argv.data());
  CliRun r{code, testing::internal::GetCapturedStdout(), testing::internal::GetCapturedStderr()};
  return r;
}

const std::vector<std::string> kBase{"--targets", "50,0,0;-50,0,0;0,50,0;0,-50,0", "--focal-mm",
                                     "50,50,50,50", "--hmin", "10", "--hmax", "100"};

std::vector<std::string> With(std::vector<std::string> extra) {
  auto a = kBase;
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

TEST(PositionCli, JsonReproducesSection422) {
  const CliRun r = Position(With({"--strategy", "opt-uniform", "--json"}));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["strategy"], "opt-uniform");
  EXPECT_NEAR(j["position"][2].get<double>(), 74.8, 0.05);
  EXPECT_GT(j["index"].get<double>(), 0.0);
  EXPECT_TRUE(j.contains("solve_time_us"));
  ASSERT_EQ(j["targets"].size(), 4u);
  EXPECT_NEAR(j["r_lim"].get<double>(), 0.05 / 10 / 30, 1e-12);
  EXPECT_TRUE(j["targets"][0].contains("optical_range"));
  EXPECT_TRUE(j["targets"][0].contains("verticality_deg"));
}

TEST(PositionCli, TableForEveryStrategy) {
  for (const char* s : {"naive-uniform", "naive-hull", "analytic", "opt-uniform", "opt-minmax"}) {
    const CliRun r = Position(With({"--strategy", s}));
    ASSERT_EQ(r.code, 0) << s << ": " << r.err;
    EXPECT_NE(r.out.find("position"), std::string::npos);
    EXPECT_NE(r.out.find(s), std::string::npos);
  }
}

TEST(PositionCli, BadInputExitsWithTwoAndSaysWhy) {
  struct Case {
    std::vector<std::string> args;
    std::string needle;
  };
  const std::vector<Case> cases{
      {{"--strategy", "greedy", "--targets", "1,2,0", "--focal-mm", "50", "--hmin", "10", "--hmax", "100"}, "strategy"},
      {{"--strategy", "opt-uniform", "--targets", "1,2", "--focal-mm", "50", "--hmin", "10", "--hmax", "100"}, "--targets"},
      {{"--strategy", "opt-uniform", "--targets", "1,2,0", "--focal-mm", "50,50", "--hmin", "10", "--hmax", "100"}, "focal_m"},
      {{"--strategy", "opt-uniform", "--targets", "1,2,0", "--focal-mm", "50", "--hmin", "100", "--hmax", "10"}, "h_min"},
      {{"--strategy", "opt-uniform", "--targets", "1,2,50", "--focal-mm", "50", "--hmin", "10", "--hmax", "100"}, "targets[0]"},
      {{"--strategy", "opt-uniform", "--targets", "1,2,0;1,2,0", "--focal-mm", "50,50", "--hmin", "10", "--hmax", "100"}, "coincide"},
      {{"--strategy", "opt-uniform", "--targets", "1,2,0", "--focal-mm", "50", "--hmin", "abc", "--hmax", "100"}, "hmin"},
      {{"--strategy", "opt-uniform", "--targets", "1,2,0", "--focal-mm", "50", "--hmax", "100"}, "hmin"},
      {{"--strategy", "opt-uniform", "--targets", "1,2,0", "--focal-mm", "50", "--hmin", "10", "--hmax", "100", "--weights", "1,2"}, "weights"},
      {{"--strategy", "opt-uniform", "--targets", "1,2,0", "--focal-mm", "50", "--hmin", "10", "--hmax", "100", "--gamma-lim-deg", "95"}, "gamma_lim"},
  };
  for (const auto& c : cases) {
    const CliRun r = Position(c.args);
    EXPECT_EQ(r.code, 2) << c.needle;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << "stderr '" << r.err << "' lacks " << c.needle;
  }
}

}  // namespace
