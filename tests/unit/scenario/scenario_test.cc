#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "swarmtrack/scenario/scenario.h"
#include "swarmtrack/test_support/support.h"

namespace swarmtrack::scenario {
namespace {

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& e : v) s += e + "\n";
  return s;
}

TEST(Scenario, ShippedPaperScenariosLoad) {
  const std::string root = test::SourceDir();
  ASSERT_FALSE(root.empty());
  for (const char* name : {"tracking-eight", "tracking-linear", "rendezvous-static", "rendezvous-manlike"}) {
    Scenario s;
    std::vector<std::string> errors;
    const auto path = std::filesystem::path(root) / "scenarios" / "paper" / (std::string(name) + ".toml");
    EXPECT_TRUE(LoadScenario(path.string(), {}, &s, &errors)) << Join(errors);
    EXPECT_EQ(s.name, name);
  }
}

TEST(Scenario, ErrorsNameFileLineFieldAndReason) {
  Scenario s;
  std::vector<std::string> errors;
  const std::string text = "vehicles = 5\n[radio]\nrange_m = -3.0\n";
  EXPECT_FALSE(ParseScenario(text, "x.toml", {}, &s, &errors));
  ASSERT_EQ(errors.size(), 1U) << Join(errors);
  EXPECT_NE(errors[0].find("x.toml:3:"), std::string::npos) << errors[0];
  EXPECT_NE(errors[0].find("radio.range_m"), std::string::npos) << errors[0];
  EXPECT_NE(errors[0].find("must be in"), std::string::npos) << errors[0];
}

TEST(Scenario, UnknownKeysAndWrongTypesAreErrors) {
  Scenario s;
  std::vector<std::string> errors;
  const std::string text = "vehicle = 5\nvehicles = \"five\"\n[camra]\nx = 1\n[target]\nmotion = \"spiral\"\n";
  EXPECT_FALSE(ParseScenario(text, "bad.toml", {}, &s, &errors));
  const std::string all = Join(errors);
  EXPECT_NE(all.find("'vehicle': is a section"), std::string::npos) << all;
  EXPECT_NE(all.find("'camra': unknown field"), std::string::npos) << all;
  EXPECT_NE(all.find("'vehicles': expected an integer, got a string"), std::string::npos) << all;
  EXPECT_NE(all.find("'spiral' is not one of"), std::string::npos) << all;
}

TEST(Scenario, SyntaxErrorsCarryTheirPosition) {
  Scenario s;
  std::vector<std::string> errors;
  EXPECT_FALSE(ParseScenario("vehicles = = 3\n", "syn.toml", {}, &s, &errors));
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors[0].rfind("syn.toml:1:", 0), 0U) << errors[0];
}

TEST(Scenario, OverridesApplyAndAreValidated) {
  Scenario s;
  std::vector<std::string> errors;
  const std::vector<Override> ok{{"vehicles", "12"}, {"target.speed", "8"}, {"estimator", "static"},
                                 {"radio.loss", "0.2"}};
  ASSERT_TRUE(ParseScenario("", "empty.toml", ok, &s, &errors)) << Join(errors);
  EXPECT_EQ(s.vehicles, 12);
  EXPECT_DOUBLE_EQ(s.target.speed_mps, 8.0);
  EXPECT_EQ(s.estimator.kind, estimation::EstimatorKind::kStatic);
  EXPECT_DOUBLE_EQ(s.radio.loss, 0.2);

  EXPECT_FALSE(ParseScenario("", "empty.toml", {{"vehicles", "0"}}, &s, &errors));
  ASSERT_EQ(errors.size(), 1U);
  EXPECT_NE(errors[0].find("--set vehicles"), std::string::npos) << errors[0];
  EXPECT_FALSE(ParseScenario("", "empty.toml", {{"estimator", "quantum"}}, &s, &errors));
  EXPECT_FALSE(ParseScenario("", "empty.toml", {{"radio.rnage_m", "3"}}, &s, &errors));
  EXPECT_NE(Join(errors).find("unknown field"), std::string::npos);
  EXPECT_FALSE(ParseScenario("", "empty.toml", {{"dt_s", "nan"}}, &s, &errors));
}

TEST(Scenario, ParseOverrideRejectsMalformed) {
  Override o;
  std::string why;
  EXPECT_FALSE(ParseOverride("vehicles", &o, &why));
  EXPECT_FALSE(ParseOverride("=3", &o, &why));
  EXPECT_TRUE(ParseOverride("a.b=c=d", &o, &why));
  EXPECT_EQ(o.key, "a.b");
  EXPECT_EQ(o.value, "c=d");
}

TEST(Scenario, RoundTripsThroughToml) {
  Scenario s;
  std::vector<std::string> errors;
  ASSERT_TRUE(ParseScenario("vehicles = 7\n[orbit]\nradius_m = 22.0\n", "a.toml", {}, &s, &errors));
  Scenario back;
  ASSERT_TRUE(ParseScenario(ToToml(s), "b.toml", {}, &back, &errors)) << Join(errors);
  EXPECT_EQ(back.vehicles, 7);
  EXPECT_DOUBLE_EQ(back.orbit.radius_m, 22.0);
}

}  // namespace
}  // namespace swarmtrack::scenario

namespace swarmtrack::scenario {
namespace {
TEST(Scenario, RawSetsAreParsedAndMalformedOnesReported) {
  const std::string root = test::SourceDir();
  ASSERT_FALSE(root.empty());
  const std::string path = root + "/scenarios/paper/tracking-eight.toml";
  Scenario s;
  std::vector<std::string> errors;
  ASSERT_TRUE(LoadScenarioWithSets(path, {"vehicles=12", "estimator=static"}, &s, &errors));
  EXPECT_EQ(s.vehicles, 12);
  EXPECT_FALSE(LoadScenarioWithSets(path, {"vehicles"}, &s, &errors));
  ASSERT_EQ(errors.size(), 1U);
  EXPECT_NE(errors[0].find("key=value"), std::string::npos);
}
}  // namespace
}  // namespace swarmtrack::scenario

namespace swarmtrack::scenario {
namespace {
TEST(Scenario, RadioDelayAndDistanceLossFieldsAreReadAndValidated) {
  Scenario s;
  std::vector<std::string> errors;
  const std::string text =
      "[radio]\ndelay_s = 0.02\ndelay_per_m_s = 1e-4\ndelay_jitter_s = 0.005\nloss = 0.1\nloss_per_m = 0.002\n";
  ASSERT_TRUE(ParseScenario(text, "r.toml", {}, &s, &errors)) << Join(errors);
  EXPECT_DOUBLE_EQ(s.radio.delay_s, 0.02);
  EXPECT_DOUBLE_EQ(s.radio.delay_per_m_s, 1e-4);
  EXPECT_DOUBLE_EQ(s.radio.delay_jitter_s, 0.005);
  EXPECT_DOUBLE_EQ(s.radio.loss_per_m, 0.002);
  EXPECT_TRUE(s.radio.has_delay());
  // Defaults: no delay, no distance-dependent loss.
  Scenario d;
  ASSERT_TRUE(ParseScenario("", "e.toml", {}, &d, &errors)) << Join(errors);
  EXPECT_FALSE(d.radio.has_delay());
  EXPECT_EQ(d.radio.loss_per_m, 0.0);
  // Round trip keeps them.
  Scenario back;
  ASSERT_TRUE(ParseScenario(ToToml(s), "b.toml", {}, &back, &errors)) << Join(errors);
  EXPECT_DOUBLE_EQ(back.radio.delay_jitter_s, 0.005);
  EXPECT_DOUBLE_EQ(back.radio.loss_per_m, 0.002);
  // --set works and every bad value names its field (file:line:col or --set).
  ASSERT_TRUE(ParseScenario("", "e.toml", {{"radio.delay_s", "0.02"}}, &s, &errors)) << Join(errors);
  EXPECT_DOUBLE_EQ(s.radio.delay_s, 0.02);
  for (const auto& [field, value] : std::vector<std::pair<std::string, std::string>>{
           {"radio.delay_s", "-0.01"}, {"radio.delay_s", "11"}, {"radio.delay_s", "nan"}, {"radio.delay_s", "inf"},
           {"radio.delay_per_m_s", "0.5"}, {"radio.delay_jitter_s", "-1"}, {"radio.loss_per_m", "1.5"},
           {"radio.loss_per_m", "\"x\""}}) {
    EXPECT_FALSE(ParseScenario("", "e.toml", {{field, value}}, &s, &errors)) << field << "=" << value;
    ASSERT_EQ(errors.size(), 1U) << Join(errors);
    EXPECT_NE(errors[0].find("--set " + field), std::string::npos) << errors[0];
  }
  EXPECT_FALSE(ParseScenario("[radio]\n\ndelay_jitter_s = -0.5\n", "f.toml", {}, &s, &errors));
  ASSERT_EQ(errors.size(), 1U) << Join(errors);
  EXPECT_NE(errors[0].find("f.toml:3:"), std::string::npos) << errors[0];
  EXPECT_NE(errors[0].find("radio.delay_jitter_s"), std::string::npos) << errors[0];
}
}  // namespace
}  // namespace swarmtrack::scenario
