#include "swarmtrack/scenario/scenario.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "swarmtrack/test_support/result.h"
#include "swarmtrack/test_support/support.h"

namespace swarmtrack::scenario {
namespace {

using test::Lines;
using test::Ok;

TEST(Scenario, ShippedPaperScenariosLoad) {
  const std::string root = test::SourceDir();
  ASSERT_FALSE(root.empty());
  for (const char* name : {"tracking-eight", "tracking-linear", "rendezvous-static", "rendezvous-manlike"}) {
    const auto path = std::filesystem::path(root) / "scenarios" / "paper" / (std::string(name) + ".toml");
    const auto s = LoadScenario(path.string(), {});
    ASSERT_TRUE(Ok(s)) << name;
    EXPECT_EQ(s->name, name);
  }
}

TEST(Scenario, ErrorsNameFileLineFieldAndReason) {
  const std::string text = "vehicles = 5\n[radio]\nrange_m = -3.0\n";
  const auto s = ParseScenario(text, "x.toml", {});
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().source, "scenario");
  EXPECT_EQ(s.error().code, static_cast<int>(ErrorCode::kInvalid));
  const auto errors = Lines(s);
  ASSERT_EQ(errors.size(), 1U) << s.error().message;
  EXPECT_NE(errors[0].find("x.toml:3:"), std::string::npos) << errors[0];
  EXPECT_NE(errors[0].find("radio.range_m"), std::string::npos) << errors[0];
  EXPECT_NE(errors[0].find("must be in"), std::string::npos) << errors[0];
}

TEST(Scenario, UnknownKeysAndWrongTypesAreErrors) {
  const std::string text = "vehicle = 5\nvehicles = \"five\"\n[camra]\nx = 1\n[target]\nmotion = \"spiral\"\n";
  const auto s = ParseScenario(text, "bad.toml", {});
  ASSERT_FALSE(s.ok());
  // Every problem of the file, one per line.
  EXPECT_EQ(Lines(s).size(), 4U) << s.error().message;
  const std::string all = s.error().message;
  EXPECT_NE(all.find("'vehicle': is a section"), std::string::npos) << all;
  EXPECT_NE(all.find("'camra': unknown field"), std::string::npos) << all;
  EXPECT_NE(all.find("'vehicles': expected an integer, got a string"), std::string::npos) << all;
  EXPECT_NE(all.find("'spiral' is not one of"), std::string::npos) << all;
}

TEST(Scenario, SyntaxErrorsCarryTheirPosition) {
  const auto s = ParseScenario("vehicles = = 3\n", "syn.toml", {});
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, static_cast<int>(ErrorCode::kSyntax));
  ASSERT_FALSE(Lines(s).empty());
  EXPECT_EQ(Lines(s)[0].rfind("syn.toml:1:", 0), 0U) << s.error().message;
}

TEST(Scenario, FilesThatCannotBeReadOrSayNothing) {
  const auto missing = LoadScenario("/nonexistent/x.toml", {});
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, static_cast<int>(ErrorCode::kCannotRead));
  EXPECT_NE(missing.error().message.find("cannot open scenario file"), std::string::npos) << missing.error().message;
  const std::string dir = test::MakeTempDir("scenario-test");
  const auto directory = LoadScenario(dir, {});
  ASSERT_FALSE(directory.ok());
  EXPECT_EQ(directory.error().code, static_cast<int>(ErrorCode::kCannotRead));
  const std::string empty = dir + "/empty.toml";
  { std::ofstream(empty) << "# nothing\n"; }
  const auto nothing = LoadScenario(empty, {});
  ASSERT_FALSE(nothing.ok());
  EXPECT_EQ(nothing.error().code, static_cast<int>(ErrorCode::kIncomplete));
  EXPECT_NE(nothing.error().message.find("'name', 'vehicles', 'duration_s', 'dt_s' missing"), std::string::npos)
      << nothing.error().message;
  std::filesystem::remove_all(dir);
}

TEST(Scenario, OverridesApplyAndAreValidated) {
  const std::vector<Override> ok{{"vehicles", "12"}, {"target.speed", "8"}, {"estimator", "static"},
                                 {"radio.loss", "0.2"}};
  const auto s = ParseScenario("", "empty.toml", ok);
  ASSERT_TRUE(Ok(s));
  EXPECT_EQ(s->vehicles, 12);
  EXPECT_DOUBLE_EQ(s->target.speed_mps, 8.0);
  EXPECT_EQ(s->estimator.kind, estimation::EstimatorKind::kStatic);
  EXPECT_DOUBLE_EQ(s->radio.loss, 0.2);

  const auto zero = ParseScenario("", "empty.toml", {{"vehicles", "0"}});
  ASSERT_EQ(Lines(zero).size(), 1U);
  EXPECT_NE(Lines(zero)[0].find("--set vehicles"), std::string::npos) << Lines(zero)[0];
  EXPECT_FALSE(ParseScenario("", "empty.toml", {{"estimator", "quantum"}}).ok());
  const auto misspelt = ParseScenario("", "empty.toml", {{"radio.rnage_m", "3"}});
  EXPECT_NE(test::Why(misspelt).find("unknown field"), std::string::npos);
  EXPECT_FALSE(ParseScenario("", "empty.toml", {{"dt_s", "nan"}}).ok());
}

TEST(Scenario, ParseOverrideRejectsMalformed) {
  EXPECT_FALSE(ParseOverride("vehicles").ok());
  EXPECT_FALSE(ParseOverride("=3").ok());
  EXPECT_EQ(ParseOverride("=3").error().code, static_cast<int>(ErrorCode::kBadOverride));
  const auto o = ParseOverride("a.b=c=d");
  ASSERT_TRUE(Ok(o));
  EXPECT_EQ(o->key, "a.b");
  EXPECT_EQ(o->value, "c=d");
}

TEST(Scenario, RoundTripsThroughToml) {
  const auto s = ParseScenario("vehicles = 7\n[orbit]\nradius_m = 22.0\n", "a.toml", {});
  ASSERT_TRUE(Ok(s));
  const auto back = ParseScenario(ToToml(*s), "b.toml", {});
  ASSERT_TRUE(Ok(back));
  EXPECT_EQ(back->vehicles, 7);
  EXPECT_DOUBLE_EQ(back->orbit.radius_m, 22.0);
}

}  // namespace
}  // namespace swarmtrack::scenario

namespace swarmtrack::scenario {
namespace {
TEST(Scenario, RawSetsAreParsedAndMalformedOnesReported) {
  const std::string root = test::SourceDir();
  ASSERT_FALSE(root.empty());
  const std::string path = root + "/scenarios/paper/tracking-eight.toml";
  const auto s = LoadScenarioWithSets(path, {"vehicles=12", "estimator=static"});
  ASSERT_TRUE(test::Ok(s));
  EXPECT_EQ(s->vehicles, 12);
  const auto bad = LoadScenarioWithSets(path, {"vehicles"});
  ASSERT_EQ(test::Lines(bad).size(), 1U);
  EXPECT_NE(test::Lines(bad)[0].find("key=value"), std::string::npos);
  // Every malformed one, one per line.
  EXPECT_EQ(test::Lines(LoadScenarioWithSets(path, {"vehicles", "=3", "seed=4"})).size(), 2U);
}
}  // namespace
}  // namespace swarmtrack::scenario

namespace swarmtrack::scenario {
namespace {
TEST(Scenario, RadioDelayAndDistanceLossFieldsAreReadAndValidated) {
  const std::string text =
      "[radio]\ndelay_s = 0.02\ndelay_per_m_s = 1e-4\ndelay_jitter_s = 0.005\nloss = 0.1\nloss_per_m = 0.002\n";
  const auto s = ParseScenario(text, "r.toml", {});
  ASSERT_TRUE(test::Ok(s));
  EXPECT_DOUBLE_EQ(s->radio.delay_s, 0.02);
  EXPECT_DOUBLE_EQ(s->radio.delay_per_m_s, 1e-4);
  EXPECT_DOUBLE_EQ(s->radio.delay_jitter_s, 0.005);
  EXPECT_DOUBLE_EQ(s->radio.loss_per_m, 0.002);
  EXPECT_TRUE(s->radio.has_delay());
  // Defaults: no delay, no distance-dependent loss.
  const auto d = ParseScenario("", "e.toml", {});
  ASSERT_TRUE(test::Ok(d));
  EXPECT_FALSE(d->radio.has_delay());
  EXPECT_EQ(d->radio.loss_per_m, 0.0);
  // Round trip keeps them.
  const auto back = ParseScenario(ToToml(*s), "b.toml", {});
  ASSERT_TRUE(test::Ok(back));
  EXPECT_DOUBLE_EQ(back->radio.delay_jitter_s, 0.005);
  EXPECT_DOUBLE_EQ(back->radio.loss_per_m, 0.002);
  // --set works and every bad value names its field (file:line:col or --set).
  const auto set = ParseScenario("", "e.toml", {{"radio.delay_s", "0.02"}});
  ASSERT_TRUE(test::Ok(set));
  EXPECT_DOUBLE_EQ(set->radio.delay_s, 0.02);
  for (const auto& [field, value] : std::vector<std::pair<std::string, std::string>>{
           {"radio.delay_s", "-0.01"}, {"radio.delay_s", "11"}, {"radio.delay_s", "nan"}, {"radio.delay_s", "inf"},
           {"radio.delay_per_m_s", "0.5"}, {"radio.delay_jitter_s", "-1"}, {"radio.loss_per_m", "1.5"},
           {"radio.loss_per_m", "\"x\""}}) {
    const auto bad = ParseScenario("", "e.toml", {{field, value}});
    EXPECT_FALSE(bad.ok()) << field << "=" << value;
    const auto errors = test::Lines(bad);
    ASSERT_EQ(errors.size(), 1U) << test::Why(bad);
    EXPECT_NE(errors[0].find("--set " + field), std::string::npos) << errors[0];
  }
  const auto jitter = ParseScenario("[radio]\n\ndelay_jitter_s = -0.5\n", "f.toml", {});
  const auto errors = test::Lines(jitter);
  ASSERT_EQ(errors.size(), 1U) << test::Why(jitter);
  EXPECT_NE(errors[0].find("f.toml:3:"), std::string::npos) << errors[0];
  EXPECT_NE(errors[0].find("radio.delay_jitter_s"), std::string::npos) << errors[0];
}
}  // namespace
}  // namespace swarmtrack::scenario
