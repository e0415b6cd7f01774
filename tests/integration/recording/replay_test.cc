// `swarmtrack replay --lockstep estimator` (domains 60-64): a 5-vehicle lockstep tracking-eight run
// recorded with `launch --record`, then fresh estimator processes alone (no world, no sensing, no
// control) on another domain and prefix, fed the recorded clock and sensing topics by replay acting
// as their world, compute exactly the recorded estimates for every vehicle and step. Exact, because
// the estimator is deterministic given its inputs (the lockstep round waits for every expected
// packet; the emulated loss is keyed by packet, not by arrival) and a replay reproduces its inputs
// bit for bit (doubles through Protobuf and back, the recorded header sequence numbers). A replay
// that leaves one vehicle's observations out does not match. Plus the bad inputs (no DDS needed).

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "swarmtrack/msg/Estimation.pb.h"
#include "swarmtrack/recording/mcap.h"
#include "swarmtrack/report/report.h"
#include "swarmtrack/test_support/support.h"

namespace swarmtrack {
namespace {

constexpr int kVehicles = 5;
constexpr int kDurationS = 10;
constexpr int kSteps = kDurationS * 20;  // tracking-eight: dt 0.05 s

std::vector<std::string> Sets() {
  return {"--set", "vehicles=" + std::to_string(kVehicles),
          "--set", "duration_s=" + std::to_string(kDurationS),
          "--set", "metrics.steady_after_s=" + std::to_string(kDurationS / 2)};
}
std::string Scenario() { return test::SourceDir() + "/scenarios/paper/tracking-eight.toml"; }

/// One estimate's numbers: valid, stage, position, velocity, covariance (row-major).
using Numbers = std::vector<double>;
using Estimates = std::map<std::pair<int, std::uint64_t>, Numbers>;  // (vehicle, step) -> numbers

Estimates RecordedEstimates(const recording::McapReader& reader) {
  Estimates out;
  for (int v = 0; v < kVehicles; ++v) {
    const int ch = reader.ChannelId("/swarmtrack/target_estimate/v" + std::to_string(v));
    if (ch < 0) continue;
    for (const auto& m : reader.messages()) {
      if (m.channel_id != ch) continue;
      wire::TargetEstimate e;
      if (!e.ParseFromString(m.data)) continue;
      Numbers n{e.valid() ? 1.0 : 0.0, static_cast<double>(e.stage())};
      for (double x : e.position()) n.push_back(x);
      for (double x : e.velocity()) n.push_back(x);
      for (double x : e.covariance()) n.push_back(x);
      out[{v, e.step()}] = n;
    }
  }
  return out;
}

Estimates CsvEstimates(const std::string& path) {
  Estimates out;
  for (const auto& row : test::ReadCsv(path)) {
    if (row.size() != 24) continue;
    Numbers n;
    for (std::size_t i = 2; i < row.size(); ++i) n.push_back(std::strtod(row[i].c_str(), nullptr));
    out[{std::atoi(row[0].c_str()), std::strtoull(row[1].c_str(), nullptr, 10)}] = n;
  }
  return out;
}

bool Same(const Numbers& a, const Numbers& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i]) && std::isnan(b[i])) continue;  // an invalid estimate's fields
    if (a[i] != b[i]) return false;
  }
  return true;
}

struct ReplayRun {
  int status = -1;
  std::string output;
  nlohmann::json stats;
  Estimates estimates;
  std::vector<int> estimator_status;
};

/// Fresh estimators on `domain`/`prefix`, fed by `swarmtrack replay ... --topics topics`.
ReplayRun ReplayIntoEstimators(const std::string& dir, const std::string& mcap, const std::string& dds, int domain,
                               const std::string& topics, const std::string& lease, const std::string& tag) {
  ReplayRun run;
  const std::string prefix = "replay" + std::to_string(::getpid()) + tag + "/";
  const std::string run_dir = dir + "/" + tag;
  std::filesystem::create_directories(run_dir);
  std::vector<pid_t> estimators;
  for (int v = 0; v < kVehicles; ++v) {
    std::vector<std::string> argv{test::BinDir() + "/swarmtrack-estimator",
                                  "--vehicle",
                                  std::to_string(v),
                                  "--scenario",
                                  Scenario(),
                                  "--dds",
                                  dds,
                                  "--domain",
                                  std::to_string(domain),
                                  "--prefix",
                                  prefix,
                                  "--lease",
                                  lease,
                                  "--discovery-timeout",
                                  "20",
                                  "--run-dir",
                                  run_dir};
    for (const auto& s : Sets()) argv.push_back(s);
    estimators.push_back(test::Spawn(argv, run_dir + "/estimator-" + std::to_string(v) + ".log"));
  }
  const auto r = test::RunCommand(test::BinDir() + "/swarmtrack replay " + mcap + " --lockstep estimator --topics " +
                                  topics + " --dds " + dds + " --domain " + std::to_string(domain) + " --prefix " +
                                  prefix + " --lease " + lease + " --discovery-timeout 20 --estimates " + run_dir +
                                  "/estimates.csv --stats " + run_dir + "/replay.json 2>&1");
  run.status = r.status;
  run.output = r.output;
  for (pid_t p : estimators) run.estimator_status.push_back(test::WaitExit(p));
  run.stats = report::ReadJsonFile(run_dir + "/replay.json");
  run.estimates = CsvEstimates(run_dir + "/estimates.csv");
  return run;
}

void RecordThenReplay(const std::string& dds, int record_domain, int replay_domain, int negative_domain) {
  ASSERT_FALSE(test::BinDir().empty());
  const std::string dir = test::MakeTempDir("replay");
  ASSERT_FALSE(dir.empty());
  SCOPED_TRACE(dds + ", files in " + dir);
  const std::string mcap = dir + "/run.mcap";
  std::string sets;
  for (const auto& s : Sets()) sets += " " + s;
  // A generous lease: a step of the recorded run must never time out under load (a timed-out round
  // is the one thing a replay cannot reproduce).
  const auto rec = test::RunCommand(test::BinDir() + "/swarmtrack launch " + Scenario() + " --quiet --dds " + dds +
                                    " --domain " + std::to_string(record_domain) + sets + " --lease 20 --record " +
                                    mcap + " --run-dir " + dir + "/run --json " + dir + "/launch.json 2>&1");
  ASSERT_EQ(rec.status, 0) << rec.output;
  recording::McapReader reader;
  std::string why;
  ASSERT_TRUE(reader.Open(mcap, &why)) << why;
  const Estimates recorded = RecordedEstimates(reader);
  ASSERT_EQ(recorded.size(), static_cast<std::size_t>(kVehicles * kSteps));

  const std::string sensing = "swarmtrack/clock,swarmtrack/observation/*,swarmtrack/vehicle_state";
  const ReplayRun ok = ReplayIntoEstimators(dir, mcap, dds, replay_domain, sensing, "20", "whole");
  ASSERT_EQ(ok.status, 0) << ok.output;
  for (int s : ok.estimator_status) EXPECT_EQ(s, 0) << "an estimator failed; logs in " << dir << "/whole";
  ASSERT_TRUE(ok.stats.is_object()) << ok.output;
  std::map<std::string, std::uint64_t> written;
  for (const auto& t : ok.stats["topics"]) written[t.value("topic", "")] = t.value("written", 0U);
  EXPECT_EQ(written.size(), 2U + kVehicles) << ok.output;  // clock, vehicle_state, observation/v0..4
  EXPECT_EQ(written["swarmtrack/clock"], kSteps + 2U);     // standby, every step, stop
  EXPECT_EQ(written["swarmtrack/vehicle_state"], static_cast<std::uint64_t>(kVehicles * kSteps));
  for (int v = 0; v < kVehicles; ++v) EXPECT_EQ(written["swarmtrack/observation/v" + std::to_string(v)], kSteps + 0U);
  EXPECT_EQ(ok.stats.value("steps", 0), kSteps);
  EXPECT_TRUE(ok.stats["dropped"].empty()) << ok.output;
  // Every vehicle and step: the fresh estimate equals the recorded one, to the bit.
  ASSERT_EQ(ok.estimates.size(), recorded.size()) << ok.output;
  int differing = 0;
  for (const auto& [key, numbers] : recorded) {
    auto it = ok.estimates.find(key);
    ASSERT_NE(it, ok.estimates.end()) << "vehicle " << key.first << " step " << key.second;
    if (!Same(it->second, numbers) && ++differing <= 5) {
      ADD_FAILURE() << "vehicle " << key.first << " step " << key.second << ": replayed estimate differs";
    }
  }
  EXPECT_EQ(differing, 0);
  EXPECT_EQ(ok.stats["estimates"].value("identical", 0), kVehicles * kSteps);
  // The recorded run did converge (the comparison is of a real tracking run, not of empty estimates).
  int valid = 0;
  for (const auto& [key, numbers] : recorded) valid += numbers[0] == 1.0 ? 1 : 0;
  EXPECT_GT(valid, kVehicles * kSteps / 2);

  // Vehicle 4's observations left out: its estimator never starts, the others lose it in step 0
  // and compute something else. A short lease: the rounds that wait for it end sooner.
  const ReplayRun missing =
      ReplayIntoEstimators(dir, mcap, dds, negative_domain,
                           "swarmtrack/clock,swarmtrack/vehicle_state,swarmtrack/observation/v0,"
                           "swarmtrack/observation/v1,swarmtrack/observation/v2,swarmtrack/observation/v3",
                           "2", "missing");
  EXPECT_NE(missing.estimator_status.back(), 0) << "estimator 4 ran without observations";
  int same = 0, compared = 0;
  for (const auto& [key, numbers] : missing.estimates) {
    auto it = recorded.find(key);
    if (it == recorded.end()) continue;
    ++compared;
    same += Same(numbers, it->second) ? 1 : 0;
  }
  EXPECT_EQ(missing.estimates.count({4, 0}), 0U);
  EXPECT_LT(same, compared) << "a replay without vehicle 4's observations still matched: " << missing.output;
}

TEST(Replay, FastDdsFreshEstimatorsReproduceTheRecordedEstimates) { RecordThenReplay("fastdds", 60, 61, 62); }
TEST(Replay, CycloneDdsFreshEstimatorsReproduceTheRecordedEstimates) { RecordThenReplay("cyclonedds", 63, 64, 65); }

// Bad input: a clear error naming what is wrong, before anything is published.
TEST(Replay, BadInputIsAClearError) {
  ASSERT_FALSE(test::BinDir().empty());
  const std::string dir = test::MakeTempDir("replay-bad");
  const std::string bin = test::BinDir() + "/swarmtrack replay ";
  auto run = [&](const std::string& args) { return test::RunCommand(bin + args + " --domain 66 2>&1"); };
  const auto help = test::RunCommand(bin + "--help");
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.output.find("--lockstep"), std::string::npos);
  const auto unknown_option = run(dir + "/x.mcap --bogus");
  EXPECT_EQ(unknown_option.status, 2) << unknown_option.output;
  const auto missing = run(dir + "/none.mcap");
  EXPECT_NE(missing.status, 0);
  EXPECT_NE(missing.output.find("none.mcap"), std::string::npos) << missing.output;

  // A small recording of our own: two observations, the second with a non-finite GPS position.
  const std::string good = dir + "/obs.mcap";
  {
    recording::McapWriter w;
    std::string why;
    ASSERT_TRUE(w.Open(good, {}, &why)) << why;
    const auto schema = w.AddSchema("swarmtrack.wire.Observation", "protobuf", "", &why);
    const auto ch = w.AddChannel("/swarmtrack/observation/v0", "protobuf", schema, {}, &why);
    for (int k = 0; k < 2; ++k) {
      wire::Observation o;
      o.set_vehicle(0);
      o.mutable_header()->set_sender(0);
      o.mutable_header()->set_sequence(static_cast<std::uint64_t>(k + 1));
      o.set_step(static_cast<std::uint64_t>(k));
      o.set_yaw_rad(0.1);
      o.set_bearing_rad(std::nan(""));
      o.add_gps_position(1.0);
      o.add_gps_position(k == 0 ? 2.0 : std::nan(""));
      o.add_gps_position(10.0);
      ASSERT_TRUE(w.Write(ch, static_cast<std::uint64_t>(k) * 50000000U, 1, o.SerializeAsString(), &why)) << why;
    }
    ASSERT_TRUE(w.Close(&why)) << why;
  }
  const auto invalid = run(good);
  EXPECT_EQ(invalid.status, 1) << invalid.output;
  EXPECT_NE(invalid.output.find("/swarmtrack/observation/v0 message 2"), std::string::npos) << invalid.output;
  const auto topic = run(good + " --topics swarmtrack/nothing");
  EXPECT_EQ(topic.status, 2) << topic.output;
  EXPECT_NE(topic.output.find("'swarmtrack/nothing' is not a wire topic"), std::string::npos) << topic.output;
  const auto no_clock = run(good + " --lockstep estimator");
  EXPECT_EQ(no_clock.status, 2) << no_clock.output;
  EXPECT_NE(no_clock.output.find("swarmtrack/clock"), std::string::npos) << no_clock.output;
  const auto bad_kind = run(good + " --lockstep world");
  EXPECT_EQ(bad_kind.status, 2) << bad_kind.output;

  // The file cut inside its data: refused, naming the cut, unless --allow-incomplete.
  const std::string bytes = test::ReadFile(good);
  ASSERT_GT(bytes.size(), 60U);
  const std::string cut = dir + "/cut.mcap";
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  const auto truncated = run(cut);
  EXPECT_EQ(truncated.status, 1) << truncated.output;
  EXPECT_NE(truncated.output.find("incomplete"), std::string::npos) << truncated.output;
}

}  // namespace
}  // namespace swarmtrack
