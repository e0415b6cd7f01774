// Every executable in the build's bin/ (what `cmake --install` installs, plus the benchmarks and
// the test tools) answers --help with exit 0 and some text, and rejects an unknown option with
// exit 2 and a message; neither writes anything into its working directory (chameleon_experiments
// once wrote its results into a new folder named "--help"). The sub-commands of `swarmtrack` too.
// Nothing here knows the list of binaries: a new one is covered by being built into bin/.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "swarmtrack/test_support/support.h"

namespace swarmtrack {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// Owned elsewhere and not yet converted (tests/fault is migrated separately): listed, not hidden.
const std::vector<std::string> kNotYetChecked{"swarmtrack_hostile_writer"};

std::vector<std::vector<std::string>> Commands() {
  std::vector<std::vector<std::string>> out;
  const std::string bin = test::BinDir();
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(bin, ec)) {
    if (!e.is_regular_file()) continue;
    if (access(e.path().c_str(), X_OK) != 0) continue;
    const std::string name = e.path().filename().string();
    if (std::find(kNotYetChecked.begin(), kNotYetChecked.end(), name) != kNotYetChecked.end()) continue;
    out.push_back({e.path().string()});
    if (name == "swarmtrack") {
      for (const char* sub : {"simulate", "launch", "position"}) out.push_back({e.path().string(), sub});
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string Show(const std::vector<std::string>& cmd) {
  std::string s;
  for (const auto& a : cmd) s += (s.empty() ? "" : " ") + fs::path(a).filename().string();
  return s;
}

bool Empty(const std::string& dir) { return fs::is_empty(dir); }

TEST(CommandLine, EveryBinaryAnswersHelpAndRejectsUnknownOptions) {
  ASSERT_FALSE(test::BinDir().empty());
  const auto commands = Commands();
  // The project's own binaries at least: the CLI, the services, the benchmarks, a test tool.
  std::vector<std::string> names;
  for (const auto& c : commands) names.push_back(Show(c));
  for (const char* must : {"swarmtrack", "swarmtrack launch", "tracking_benchmarks", "chameleon_experiments"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), must), names.end()) << must << " not in " << test::BinDir();
  }
  for (const auto& cmd : commands) {
    SCOPED_TRACE(Show(cmd));
    const std::string cwd = test::MakeTempDir("help");
    ASSERT_FALSE(cwd.empty());
    auto help = cmd;
    help.push_back("--help");
    const auto h = test::RunProgram(help, cwd, 60s);
    EXPECT_EQ(h.status, 0) << h.output;
    EXPECT_FALSE(h.output.empty()) << "--help printed nothing";
    EXPECT_TRUE(Empty(cwd)) << "--help wrote into its working directory " << cwd;
    auto bogus = cmd;
    bogus.push_back("--no-such-option");
    const auto b = test::RunProgram(bogus, cwd, 60s);
    EXPECT_EQ(b.status, 2) << b.output;
    EXPECT_FALSE(b.output.empty()) << "an unknown option was rejected without a message";
    EXPECT_TRUE(Empty(cwd)) << "an unknown option left something in " << cwd;
    fs::remove_all(cwd);
  }
  std::cout << commands.size() << " commands checked; not yet: " << kNotYetChecked.size() << "\n";
}

}  // namespace
}  // namespace swarmtrack
