#include "swarmtrack/videography/scenario.h"

#include <gtest/gtest.h>

#include <cstdlib>

#include "swarmtrack/test_support/result.h"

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
  const auto s = ParseVideographyScenario(kMinimal, "x.toml", {});
  ASSERT_TRUE(test::Ok(s));
  EXPECT_EQ(s->shots.size(), 1u);
  EXPECT_EQ(s->obstacles.size(), 1u);

  std::string bad = kMinimal;
  bad.replace(bad.find("rho_m = 4.0"), 11, "rho_m = -1.0");
  const auto rho = ParseVideographyScenario(bad, "x.toml", {});
  ASSERT_FALSE(rho.ok());
  EXPECT_EQ(rho.error().source, "videography");
  EXPECT_EQ(rho.error().code, static_cast<int>(ErrorCode::kInvalidScenario));
  ASSERT_EQ(test::Lines(rho).size(), 1u);
  EXPECT_EQ(test::Lines(rho)[0], "x.toml:9:9: field 'shots[0].rho_m': must be in (0, 1000] (got -1)");

  bad = kMinimal;
  bad.replace(bad.find("tau_s"), 5, "tau_x");
  std::string why = test::Why(ParseVideographyScenario(bad, "x.toml", {}));
  EXPECT_NE(why.find("x.toml:12:9: field 'shots[0].tau_x': unknown field"), std::string::npos) << why;

  // Cross-field: a shot window beyond the lap, located at the field.
  bad = kMinimal;
  bad.replace(bad.find("tf_s = 20.0"), 11, "tf_s = 50.0");
  why = test::Why(ParseVideographyScenario(bad, "x.toml", {}));
  EXPECT_NE(why.find("x.toml:11:8: field 'shots[0].tf_s': must be within the lap"), std::string::npos) << why;
  // The car's path through an obstacle.
  bad = kMinimal;
  bad.replace(bad.find("centre = [0.0, 5.0, 1.0]"), 24, "centre = [0.0, 0.0, 0.0]");
  why = test::Why(ParseVideographyScenario(bad, "x.toml", {}));
  EXPECT_NE(why.find("field 'obstacles[0]': the target's nominal path passes within"), std::string::npos) << why;
  // A wrong type.
  bad = kMinimal;
  bad.replace(bad.find("drones = 2"), 10, "drones = \"two\"");
  const auto type = ParseVideographyScenario(bad, "x.toml", {});
  ASSERT_FALSE(test::Lines(type).empty());
  EXPECT_EQ(test::Lines(type).at(0), "x.toml:2:10: field 'drones': expected an integer");
  // A file that is not there.
  const auto missing = LoadVideographyScenario("/nonexistent/v.toml", {});
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, static_cast<int>(ErrorCode::kCannotRead));
}

TEST(VideographyScenario, SetOverridesAnyField) {
  const auto s =
      ParseVideographyScenario(kMinimal, "x.toml", {"drones=1", "shots[0].tau_s=4", "planner.samples_per_shot=7"});
  ASSERT_TRUE(test::Ok(s));
  EXPECT_EQ(s->drones, 1);
  EXPECT_DOUBLE_EQ(s->shots[0].tau_s, 4.0);
  EXPECT_EQ(s->planner.samples_per_shot, 7);
  EXPECT_EQ(test::Why(ParseVideographyScenario(kMinimal, "x.toml", {"drones=0"})),
            "--set drones: must be in [1, 100] (got 0)");
  std::string why = test::Why(ParseVideographyScenario(kMinimal, "x.toml", {"shots[3].tau_s=4"}));
  EXPECT_NE(why.find("index out of range"), std::string::npos) << why;
  why = test::Why(ParseVideographyScenario(kMinimal, "x.toml", {"nonsense"}));
  EXPECT_NE(why.find("expected key=value"), std::string::npos) << why;
  // Every --set that does not apply, one per line.
  EXPECT_EQ(test::Lines(ParseVideographyScenario(kMinimal, "x.toml", {"nonsense", "shots[3].tau_s=4"})).size(), 2u);
}

TEST(VideographyScenario, ShippedScenariosLoadAndPlan) {
  for (const char* name : {"paper-nine-shots.toml", "overlap-team.toml"}) {
    const std::string path = SourceDir() + "/scenarios/videography/" + name;
    const auto s = LoadVideographyScenario(path, {});
    ASSERT_TRUE(test::Ok(s));
    const auto planned = PlanShots(*s, {});
    ASSERT_TRUE(test::Ok(planned));
    const Plan& plan = *planned;
    ASSERT_EQ(plan.result.status, AssignmentStatus::kOptimal) << name << ": " << plan.result.diagnosis;
    std::string why;
    EXPECT_TRUE(CheckAssignment(plan.problem, plan.result.assignment, &why)) << name << ": " << why;
    EXPECT_EQ(plan.warmup.size(), 10u);
    for (const auto& c : plan.problem.candidates) EXPECT_LE(c.size(), 20u);
  }
}

// The second scenario's point: one drone cannot cover shots 2 and 3, and the planner says so.
TEST(VideographyScenario, OneDroneCannotCoverOverlappingShots) {
  const auto s = LoadVideographyScenario(SourceDir() + "/scenarios/videography/overlap-team.toml", {"drones=1"});
  ASSERT_TRUE(test::Ok(s));
  const auto planned = PlanShots(*s, {});
  ASSERT_TRUE(test::Ok(planned));
  const Plan& plan = *planned;
  ASSERT_EQ(plan.result.status, AssignmentStatus::kInfeasible);
  EXPECT_NE(plan.result.diagnosis.find("shots 2 and 3 overlap"), std::string::npos) << plan.result.diagnosis;
  EXPECT_NE(plan.result.diagnosis.find("only 1 drone is free"), std::string::npos) << plan.result.diagnosis;
}

}  // namespace
}  // namespace swarmtrack::videography
