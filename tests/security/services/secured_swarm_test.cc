// A secured swarm under attack (ctest labels security, fault): a 5-vehicle tracking-eight lockstep
// launch with `--security`, run clean and then with two hostile writers beside it:
//   - an outsider (no credentials) running every attack the hostile writer knows (flood, restamp,
//     consensus-ahead, state-future, a forged stop): DDS Security must not let it hear anything;
//   - an insider with vehicle 3's estimator identity re-stamping vehicle 2's consensus packets (the
//     spoofing attack of issue 12): the receivers must reject those by the sender binding (its
//     partition says vehicle 3), before our admission checks ever see them.
// Each assertion fails with security off: the outsider would hear the swarm, the insider's packets
// would reach admission (counted there as conflicts) instead of the binding's rejections.
// The attacked run's figures must equal the clean secured run's.
// Also: `swarmtrack vehicle|world --security` refuse bad material before anything starts, and
// `swarmtrack compose --security` mounts it read-only into every service.

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "swarmtrack/test_support/support.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using swarmtrack::test::BinDir;
using swarmtrack::test::ReadFile;
using swarmtrack::test::RunCommand;
using swarmtrack::test::SourceDir;
using swarmtrack::test::Spawn;
using swarmtrack::test::WaitExit;

json ReadJson(const std::string& path) { return json::parse(ReadFile(path), nullptr, /*allow_exceptions=*/false); }

/// The number after "KEY " in a hostile writer's log; -1 when it is not there.
long long Figure(const std::string& log, const std::string& key) {
  const auto at = log.rfind("\n" + key + " ");
  if (at == std::string::npos) return -1;
  return std::stoll(log.substr(at + key.size() + 2));
}

class SecuredSwarm : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new std::string(swarmtrack::test::MakeTempDir("secured-swarm"));
    const auto r = RunCommand(BinDir() + "/swarmtrack security init " + Dir() +
                              " --vehicles 5 --roles world,sensing,estimator,control 2>&1");
    init_ok_ = r.status == 0;
    init_output_ = new std::string(r.output);
  }
  static void TearDownTestSuite() {
    delete root_;
    delete init_output_;
  }
  static std::string Dir() { return *root_ + "/security"; }
  static std::string* root_;
  static std::string* init_output_;
  static bool init_ok_;
};
std::string* SecuredSwarm::root_ = nullptr;
std::string* SecuredSwarm::init_output_ = nullptr;
bool SecuredSwarm::init_ok_ = false;

struct LaunchResult {
  int exit = -1;
  json result;  ///< the world's result.json
  std::string dir;
  std::vector<json> estimators;  ///< counters-vN.json
  std::string outsider_log, insider_log;
};

const std::vector<std::string> kSets{"vehicles=5", "duration_s=10", "metrics.steady_after_s=5"};

/// One secured launch (Cyclone DDS) on `domain`, in root/name; with `attack`, the two hostile
/// writers beside it.
LaunchResult Launch(const std::string& root, const std::string& name, int domain, const std::string& security,
                    bool attack) {
  LaunchResult r;
  r.dir = root + "/" + name;
  fs::create_directories(r.dir);
  const std::string prefix = "secswarm" + std::to_string(getpid()) + name + "/";
  std::vector<std::string> a{BinDir() + "/swarmtrack",
                             "launch",
                             SourceDir() + "/scenarios/paper/tracking-eight.toml",
                             "--quiet",
                             "--dds",
                             "cyclonedds",
                             "--domain",
                             std::to_string(domain),
                             "--prefix",
                             prefix,
                             "--run-dir",
                             r.dir + "/run",
                             "--security",
                             security,
                             // A lockstep round waits up to half the lease for a live neighbour:
                             // at load 15-22 (encrypted, beside a flooding attacker) 1 s was
                             // sometimes too short (1-2 round timeouts per estimator, RMSE
                             // 0.27402 against 0.27337 m). Nobody is killed here, so a long
                             // lease costs nothing and keeps the comparison about the attackers.
                             "--lease",
                             "10"};
  for (const auto& s : kSets) {
    a.push_back("--set");
    a.push_back(s);
  }
  const pid_t launch = Spawn(a, r.dir + "/launch.out");
  pid_t outsider = -1, insider = -1;
  if (attack) {
    const std::vector<std::string> common{SWARMTRACK_HOSTILE_PATH,
                                          "--domain",
                                          std::to_string(domain),
                                          "--prefix",
                                          prefix,
                                          "--vehicles",
                                          "5",
                                          "--timeout-s",
                                          "300",
                                          "--victim",
                                          "2"};
    auto with = [&](std::vector<std::string> extra) {
      std::vector<std::string> v = common;
      v.insert(v.end(), extra.begin(), extra.end());
      return v;
    };
    outsider = Spawn(with({"--dds", "fastdds", "--attack", "flood,restamp,consensus-ahead,state-future,stop,blind"}),
                     r.dir + "/outsider.log");
    insider = Spawn(
        with({"--dds", "cyclonedds", "--attack", "restamp", "--security", security, "--identity", "v3-estimator"}),
        r.dir + "/insider.log");
  }
  r.exit = WaitExit(launch);
  for (const pid_t p : {outsider, insider}) {
    if (p > 0) {
      kill(p, SIGTERM);  // the insider ends on the stop tick already; the outsider never sees it
      (void)WaitExit(p);
    }
  }
  r.outsider_log = ReadFile(r.dir + "/outsider.log");
  r.insider_log = ReadFile(r.dir + "/insider.log");
  r.result = ReadJson(r.dir + "/run/result.json");
  for (int v = 0; v < 5; ++v) r.estimators.push_back(ReadJson(r.dir + "/run/counters-v" + std::to_string(v) + ".json"));
  return r;
}

std::uint64_t Sum(const std::vector<json>& estimators, const std::string& what) {
  std::uint64_t s = 0;
  for (const auto& e : estimators) {
    if (!e.is_object()) continue;
    if (what == "rejected_from_2") {
      // Vehicle 2's own file has no link from 2 unless somebody else spoke as 2.
      const json& links = e.contains("consensus") ? e["consensus"] : json::object();
      if (links.contains("2") && links["2"].is_object()) s += links["2"].value("rejected", std::uint64_t{0});
    } else if (what == "conflicts" && e.contains("admission")) {
      s += e["admission"]["consensus"].value("conflicts", std::uint64_t{0});
      s += e["admission"]["consensus"].value("duplicates", std::uint64_t{0});
    }
  }
  return s;
}

TEST_F(SecuredSwarm, AttackersChangeNothing) {
  ASSERT_TRUE(init_ok_) << *init_output_;
  const LaunchResult clean = Launch(*root_, "clean", 151, Dir(), false);
  ASSERT_EQ(clean.exit, 0) << "see " << clean.dir;
  ASSERT_TRUE(clean.result.is_object()) << "no result; see " << clean.dir;
  const LaunchResult attacked = Launch(*root_, "attacked", 153, Dir(), true);
  EXPECT_EQ(attacked.exit, 0) << "see " << attacked.dir;
  ASSERT_TRUE(attacked.result.is_object()) << "no result; see " << attacked.dir;

  // The swarm flew as if alone: every step, nobody dropped, the clean run's accuracy.
  EXPECT_EQ(attacked.result.value("steps", 0), clean.result.value("steps", 1));
  EXPECT_EQ(attacked.result["dropped"].size(), 0U) << attacked.result["dropped"];
  ASSERT_TRUE(clean.result["rmse_m"].is_number());
  ASSERT_TRUE(attacked.result["rmse_m"].is_number());
  EXPECT_DOUBLE_EQ(attacked.result["rmse_m"].get<double>(), clean.result["rmse_m"].get<double>())
      << "the attacked secured run differs from the clean one; see " << attacked.dir;

  // The outsider was never let in: it heard nothing (not a clock tick, not a packet), while it
  // wrote blind (forged stops and consensus packets) all along.
  EXPECT_EQ(Figure(attacked.outsider_log, "HEARD"), 0) << attacked.outsider_log;
  EXPECT_GT(Figure(attacked.outsider_log, "SENT"), 0) << attacked.outsider_log;
  // The insider was in (it heard the swarm and wrote), and what it wrote as vehicle 2 was rejected
  // by the sender binding; none of it reached the admission checks.
  EXPECT_GT(Figure(attacked.insider_log, "HEARD"), 0) << attacked.insider_log;
  EXPECT_GT(Figure(attacked.insider_log, "SENT"), 0) << attacked.insider_log;
  EXPECT_GT(Sum(attacked.estimators, "rejected_from_2"), 0U) << "no forged packet was rejected; see " << attacked.dir;
  EXPECT_EQ(Sum(clean.estimators, "rejected_from_2"), 0U);
  EXPECT_EQ(Sum(attacked.estimators, "conflicts"), Sum(clean.estimators, "conflicts"))
      << "forged packets reached the admission checks; see " << attacked.dir;
}

TEST_F(SecuredSwarm, HostCommandsRefuseBadMaterial) {
  ASSERT_TRUE(init_ok_) << *init_output_;
  const std::string bad = *root_ + "/bad";
  fs::create_directories(bad);
  fs::copy(Dir(), bad, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  fs::remove(bad + "/identities/v1-control/cyclonedds/key.pem");
  const std::string scenario = SourceDir() + "/scenarios/paper/tracking-eight.toml";
  const auto vehicle = RunCommand(BinDir() + "/swarmtrack vehicle " + scenario +
                                  " --id 1 --dds cyclonedds --security " + bad + " --run-dir " + *root_ + "/v1 2>&1");
  EXPECT_EQ(vehicle.status, 2) << vehicle.output;
  EXPECT_NE(vehicle.output.find("v1-control/cyclonedds/key.pem"), std::string::npos) << vehicle.output;
  const auto world = RunCommand(BinDir() + "/swarmtrack world " + scenario + " --security " + *root_ +
                                "/missing --run-dir " + *root_ + "/w 2>&1");
  EXPECT_EQ(world.status, 2) << world.output;
  EXPECT_NE(world.output.find("missing/"), std::string::npos) << world.output;
  // With server discovery there is no secured path: refused, not run insecurely.
  const auto server =
      RunCommand(BinDir() + "/swarmtrack vehicle " + scenario +
                 " --id 0 --discovery server --discovery-server 127.0.0.1:11811 --security " + Dir() + " 2>&1");
  EXPECT_EQ(server.status, 2) << server.output;
  EXPECT_NE(server.output.find("--security with --discovery server"), std::string::npos) << server.output;
  // Nothing was started: no run directory has a log.
  EXPECT_FALSE(fs::exists(*root_ + "/v1/sensing-1.log"));
}

TEST_F(SecuredSwarm, ComposeMountsTheMaterial) {
  ASSERT_TRUE(init_ok_) << *init_output_;
  const std::string scenario = SourceDir() + "/scenarios/paper/tracking-eight.toml";
  const auto out = RunCommand(BinDir() + "/swarmtrack compose --vehicles 5 " + scenario + " --dds mixed --security " +
                              Dir() + " 2>&1");
  ASSERT_EQ(out.status, 0) << out.output;
  // Every service (the world and 5 vehicles) mounts it read-only and passes it on.
  std::size_t mounts = 0, flags = 0;
  for (std::size_t at = out.output.find(Dir() + ":/etc/swarmtrack/security:ro"); at != std::string::npos;
       at = out.output.find(Dir() + ":/etc/swarmtrack/security:ro", at + 1)) {
    ++mounts;
  }
  for (std::size_t at = out.output.find(R"("--security", "/etc/swarmtrack/security")"); at != std::string::npos;
       at = out.output.find(R"("--security", "/etc/swarmtrack/security")", at + 1)) {
    ++flags;
  }
  EXPECT_EQ(mounts, 6U) << out.output;
  EXPECT_EQ(flags, 6U) << out.output;
  // Material for 2 vehicles does not cover a 5-vehicle swarm: named, refused.
  const auto small = RunCommand(BinDir() + "/swarmtrack security init " + *root_ +
                                "/small --vehicles 2 --roles world,sensing,estimator,control 2>&1");
  ASSERT_EQ(small.status, 0) << small.output;
  const auto refused =
      RunCommand(BinDir() + "/swarmtrack compose --vehicles 5 " + scenario + " --security " + *root_ + "/small 2>&1");
  EXPECT_EQ(refused.status, 2) << refused.output;
  EXPECT_NE(refused.output.find("v2-"), std::string::npos) << refused.output;
}

}  // namespace
