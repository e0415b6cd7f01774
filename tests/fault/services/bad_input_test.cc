// Bad input is refused at the door (issue 13): each case exits 2 with a message naming what is
// wrong, before any process starts or any participant joins a domain.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "swarmtrack/test_support/support.h"

namespace {

using swarmtrack::test::Env;
using swarmtrack::test::RunCommand;
using Outcome = swarmtrack::test::CommandResult;

class BadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    bin_ = Env("SWARMTRACK_BIN_DIR");
    src_ = Env("SWARMTRACK_SOURCE_DIR");
    ASSERT_FALSE(bin_.empty());
    dir_ = "/tmp/swarmtrack-bad-input-" + std::to_string(::getpid());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_ + "/run");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path) << text;
    return path;
  }
  /// `swarmtrack launch` with a run directory of its own: refused means no process was started.
  void ExpectLaunchRefused(const std::string& args, const std::string& message) {
    const Outcome o =
        RunCommand(bin_ + "/swarmtrack launch " + args + " --quiet --domain 49 --run-dir " + dir_ + "/run");
    EXPECT_EQ(o.status, 2) << args << "\n" << o.output;
    EXPECT_NE(o.output.find(message), std::string::npos) << args << "\n" << o.output;
    bool logs = false;
    for (const auto& e : std::filesystem::directory_iterator(dir_ + "/run"))
      logs = logs || e.path().extension() == ".log";
    EXPECT_FALSE(logs) << args << ": processes were started";
  }
  std::string bin_, src_, dir_;
};

TEST_F(BadInput, ScenarioFilesThatSayNothing) {
  ExpectLaunchRefused(Write("empty.toml", ""), "not a complete scenario file");
  ExpectLaunchRefused(Write("comments.toml", "# only a comment\n\n# and another\n"), "not a complete scenario file");
  // Cut off at a line boundary (the head of tracking-eight, without its vehicles and times) and in
  // the middle of a value.
  std::ifstream in(src_ + "/scenarios/paper/tracking-eight.toml");
  std::string text, line;
  for (int i = 0; i < 10 && std::getline(in, line); ++i) text += line + "\n";
  ASSERT_NE(text.find("name ="), std::string::npos) << text;
  ExpectLaunchRefused(Write("head.toml", text), "'vehicles', 'duration_s', 'dt_s' missing");
  ExpectLaunchRefused(Write("cut.toml", text + "vehicles = 5\nduration_s = 6"), "cut.toml:");
  ExpectLaunchRefused(dir_, "is a directory, not a scenario file");
  const Outcome s = RunCommand(bin_ + "/swarmtrack simulate " + dir_ + "/empty.toml --runs 1 --quiet");
  EXPECT_EQ(s.status, 2) << s.output;
  EXPECT_NE(s.output.find("not a complete scenario file"), std::string::npos) << s.output;
}

TEST_F(BadInput, LimitsAndNumbers) {
  const std::string eight = src_ + "/scenarios/paper/tracking-eight.toml";
  // The services' limit (GroundTruth carries 64 vehicles), checked by launch before anything starts.
  ExpectLaunchRefused(eight + " --set vehicles=65", "field 'vehicles'");
  ExpectLaunchRefused(eight + " --set vehicles=65", "at most 64");
  ExpectLaunchRefused(eight + " --lease nan", "--lease");
  ExpectLaunchRefused(eight + " --discovery-timeout nan", "--discovery-timeout");
  ExpectLaunchRefused(eight + " --restart sometimes", "--restart");
  ExpectLaunchRefused(eight + " --restart on-failure --backoff nan", "back-off");
  ExpectLaunchRefused(eight + " --restart on-failure --max-restarts -5", "max restarts");
  const Outcome e = RunCommand(bin_ + "/swarmtrack-estimator --vehicle 0 --scenario " + eight + " --set vehicles=65");
  EXPECT_EQ(e.status, 2) << e.output;
  EXPECT_NE(e.output.find("field 'vehicles'"), std::string::npos) << e.output;
  for (const std::string seed : {"-5", "1.5", "x", "18446744073709551616"}) {
    const Outcome o = RunCommand(bin_ + "/swarmtrack simulate " + eight + " --runs 1 --quiet --seed " + seed);
    EXPECT_EQ(o.status, 2) << seed << "\n" << o.output;
    EXPECT_NE(o.output.find("--seed"), std::string::npos) << seed << "\n" << o.output;
  }
  const Outcome ok =
      RunCommand(bin_ + "/swarmtrack simulate " + eight +
                 " --runs 1 --quiet --set duration_s=0.5 --set metrics.steady_after_s=0.2 --seed 18446744073709551615");
  EXPECT_EQ(ok.status, 0) << ok.output;
}

TEST_F(BadInput, HostileWriterHelp) {
  // Prints its usage and exits (before: joined domain 0 and attacked it for 120 s).
  const Outcome h = RunCommand(std::string(SWARMTRACK_HOSTILE_PATH) + " --help");
  EXPECT_EQ(h.status, 0) << h.output;
  EXPECT_NE(h.output.find("usage: swarmtrack_hostile_writer"), std::string::npos) << h.output;
  const Outcome u = RunCommand(std::string(SWARMTRACK_HOSTILE_PATH) + " --frobnicate 1");
  EXPECT_EQ(u.status, 2) << u.output;
  const Outcome p = RunCommand(std::string(SWARMTRACK_HOSTILE_PATH) + " --dds cyclonedds --vehicles 5");
  EXPECT_EQ(p.status, 2) << "no --prefix: must not attack whatever runs on domain 0\n" << p.output;
}

}  // namespace
