#include "swarmtrack/videography/scenario.h"

#include <gtest/gtest.h>

#include <cstdlib>

namespace swarmtrack::videography {
namespace {

std::string SourceDir() {
  const char* s = std::getenv("SWARMTRACK_SOURCE_DIR");
  return s != nullptr ? s : ".";
}

const char* kMinimal = R"(name = "t"
drones = 2
[target]
lap_s = 40.0
[[obstacles]]
centre = [0.0, 5.0, 1.0]
semi_axes = [1.0, 1.0, 1.0]
[[shots]]
rho_m = 4.0
t0_s = 0.0
tf_s = 20.0
tau_s = 5.0
)";

TEST(VideographyScenario, ErrorsNameFileLineAndField) {
  VideographyScenario s;
  std::vector<std::string> errors;
  ASSERT_TRUE(ParseVideographyScenario(kMinimal, "x.toml", {}, &s, &errors)) << errors.at(0);
  EXPECT_EQ(s.shots.size(), 1u);
  EXPECT_EQ(s.obstacles.size(), 1u);

  std::string bad = kMinimal;
  bad.replace(bad.find("rho_m = 4.0"), 11, "rho_m = -1.0");
  ASSERT_FALSE(ParseVideographyScenario(bad, "x.toml", {}, &s, &errors));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0], "x.toml:9:9: field 'shots[0].rho_m': must be in (0, 1000] (got -1)");

  bad = kMinimal;
  bad.replace(bad.find("tau_s"), 5, "tau_x");
  ASSERT_FALSE(ParseVideographyScenario(bad, "x.toml", {}, &s, &errors));
  EXPECT_NE(errors.at(0).find("x.toml:12:9: field 'shots[0].tau_x': unknown field"), std::string::npos) << errors[0];

  // Cross-field: a shot window beyond the lap, located at the field.
  bad = kMinimal;
  bad.replace(bad.find("tf_s = 20.0"), 11, "tf_s = 50.0");
  ASSERT_FALSE(ParseVideographyScenario(bad, "x.toml", {}, &s, &errors));
  EXPECT_NE(errors.at(0).find("x.toml:11:8: field 'shots[0].tf_s': must be within the lap"), std::string::npos)
      << errors[0];
  // The car's path through an obstacle.
  bad = kMinimal;
  bad.replace(bad.find("centre = [0.0, 5.0, 1.0]"), 24, "centre = [0.0, 0.0, 0.0]");
  ASSERT_FALSE(ParseVideographyScenario(bad, "x.toml", {}, &s, &errors));
  EXPECT_NE(errors.at(0).find("field 'obstacles[0]': the target's nominal path passes within"), std::string::npos)
      << errors[0];
  // A wrong type.
  bad = kMinimal;
  bad.replace(bad.find("drones = 2"), 10, "drones = \"two\"");
  ASSERT_FALSE(ParseVideographyScenario(bad, "x.toml", {}, &s, &errors));
  EXPECT_EQ(errors.at(0), "x.toml:2:10: field 'drones': expected an integer");
}

TEST(VideographyScenario, SetOverridesAnyField) {
  VideographyScenario s;
  std::vector<std::string> errors;
  ASSERT_TRUE(ParseVideographyScenario(kMinimal, "x.toml",
                                       {"drones=1", "shots[0].tau_s=4", "planner.samples_per_shot=7"}, &s, &errors))
      << errors.at(0);
  EXPECT_EQ(s.drones, 1);
  EXPECT_DOUBLE_EQ(s.shots[0].tau_s, 4.0);
  EXPECT_EQ(s.planner.samples_per_shot, 7);
  ASSERT_FALSE(ParseVideographyScenario(kMinimal, "x.toml", {"drones=0"}, &s, &errors));
  EXPECT_EQ(errors.at(0), "--set drones: must be in [1, 100] (got 0)");
  ASSERT_FALSE(ParseVideographyScenario(kMinimal, "x.toml", {"shots[3].tau_s=4"}, &s, &errors));
  EXPECT_NE(errors.at(0).find("index out of range"), std::string::npos) << errors[0];
  ASSERT_FALSE(ParseVideographyScenario(kMinimal, "x.toml", {"nonsense"}, &s, &errors));
  EXPECT_NE(errors.at(0).find("expected key=value"), std::string::npos) << errors[0];
}

TEST(VideographyScenario, ShippedScenariosLoadAndPlan) {
  for (const char* name : {"paper-nine-shots.toml", "overlap-team.toml"}) {
    VideographyScenario s;
    std::vector<std::string> errors;
    const std::string path = SourceDir() + "/scenarios/videography/" + name;
    ASSERT_TRUE(LoadVideographyScenario(path, {}, &s, &errors)) << errors.at(0);
    Plan plan;
    std::string why;
    ASSERT_TRUE(PlanShots(s, {}, &plan, &why)) << why;
    ASSERT_EQ(plan.result.status, AssignmentStatus::kOptimal) << name << ": " << plan.result.diagnosis;
    EXPECT_TRUE(CheckAssignment(plan.problem, plan.result.assignment, &why)) << name << ": " << why;
    EXPECT_EQ(plan.warmup.size(), 10u);
    for (const auto& c : plan.problem.candidates) EXPECT_LE(c.size(), 20u);
  }
}

// The second scenario's point: one drone cannot cover shots 2 and 3, and the planner says so.
TEST(VideographyScenario, OneDroneCannotCoverOverlappingShots) {
  VideographyScenario s;
  std::vector<std::string> errors;
  ASSERT_TRUE(
      LoadVideographyScenario(SourceDir() + "/scenarios/videography/overlap-team.toml", {"drones=1"}, &s, &errors))
      << errors.at(0);
  Plan plan;
  std::string why;
  ASSERT_TRUE(PlanShots(s, {}, &plan, &why)) << why;
  ASSERT_EQ(plan.result.status, AssignmentStatus::kInfeasible);
  EXPECT_NE(plan.result.diagnosis.find("shots 2 and 3 overlap"), std::string::npos) << plan.result.diagnosis;
  EXPECT_NE(plan.result.diagnosis.find("only 1 drone is free"), std::string::npos) << plan.result.diagnosis;
}

}  // namespace
}  // namespace swarmtrack::videography
