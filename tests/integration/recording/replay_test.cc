// `swarmtrack replay --lockstep estimator` (domains 60-66; secured, 67-69): a 5-vehicle lockstep tracking-eight run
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
#include "swarmtrack/test_support/result.h"
#include "swarmtrack/test_support/support.h"
#include "swarmtrack/transport/transport.h"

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
    const auto ch = reader.ChannelId("/swarmtrack/target_estimate/v" + std::to_string(v));
    if (!ch) continue;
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

std::string PrefixOf(const std::string& tag) { return "replay" + std::to_string(::getpid()) + tag + "/"; }

/// Fresh estimators on `domain` and PrefixOf(tag), fed by `swarmtrack replay ... --topics topics`;
/// with `security` (a `security init` directory) every one of them with its own identity.
ReplayRun ReplayIntoEstimators(const std::string& dir, const std::string& mcap, const std::string& dds, int domain,
                               const std::string& topics, const std::string& lease, const std::string& tag,
                               const std::string& security = "") {
  ReplayRun run;
  const std::string prefix = PrefixOf(tag);
  // Secured discovery is a PKI-DH handshake per pair of participants: slower on a loaded host.
  const std::string discovery = security.empty() ? "20" : "90";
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
                                  discovery,
                                  "--run-dir",
                                  run_dir};
    for (const auto& s : Sets()) argv.push_back(s);
    if (!security.empty()) {
      argv.push_back("--security");
      argv.push_back(security);
    }
    estimators.push_back(test::Spawn(argv, run_dir + "/estimator-" + std::to_string(v) + ".log"));
  }
  const auto r = test::RunCommand(test::BinDir() + "/swarmtrack replay " + mcap + " --lockstep estimator --topics " +
                                  topics + " --dds " + dds + " --domain " + std::to_string(domain) + " --prefix " +
                                  prefix + " --lease " + lease + (security.empty() ? "" : " --security " + security) +
                                  " --discovery-timeout " + discovery + " --estimates " + run_dir +
                                  "/estimates.csv --stats " + run_dir + "/replay.json 2>&1");
  run.status = r.status;
  run.output = r.output;
  for (pid_t p : estimators) run.estimator_status.push_back(test::WaitExit(p));
  run.stats = report::ReadJsonFile(run_dir + "/replay.json");
  run.estimates = CsvEstimates(run_dir + "/estimates.csv");
  return run;
}

/// A 5-vehicle lockstep run recorded by `launch --record` into dir/run.mcap; its estimates.
void Record(const std::string& dir, const std::string& dds, int domain, Estimates* recorded) {
  const std::string mcap = dir + "/run.mcap";
  std::string sets;
  for (const auto& s : Sets()) sets += " " + s;
  // A generous lease: a step of the recorded run must never time out under load (a timed-out round
  // is the one thing a replay cannot reproduce).
  const auto rec = test::RunCommand(test::BinDir() + "/swarmtrack launch " + Scenario() + " --quiet --dds " + dds +
                                    " --domain " + std::to_string(domain) + sets + " --lease 20 --record " + mcap +
                                    " --run-dir " + dir + "/run --json " + dir + "/launch.json 2>&1");
  ASSERT_EQ(rec.status, 0) << rec.output;
  recording::McapReader reader;
  ASSERT_TRUE(test::Ok(reader.Open(mcap)));
  *recorded = RecordedEstimates(reader);
  ASSERT_EQ(recorded->size(), static_cast<std::size_t>(kVehicles * kSteps));
}

const char* const kSensing = "swarmtrack/clock,swarmtrack/observation/*,swarmtrack/vehicle_state";

/// All the fresh estimates, and each equal to the recorded one.
void ExpectSameEstimates(const ReplayRun& run, const Estimates& recorded) {
  ASSERT_EQ(run.estimates.size(), recorded.size()) << run.output;
  int differing = 0;
  for (const auto& [key, numbers] : recorded) {
    auto it = run.estimates.find(key);
    ASSERT_NE(it, run.estimates.end()) << "vehicle " << key.first << " step " << key.second;
    if (!Same(it->second, numbers) && ++differing <= 5) {
      ADD_FAILURE() << "vehicle " << key.first << " step " << key.second << ": replayed estimate differs";
    }
  }
  EXPECT_EQ(differing, 0);
  EXPECT_EQ(run.stats["estimates"].value("identical", 0), kVehicles * kSteps);
}

void RecordThenReplay(const std::string& dds, int record_domain, int replay_domain, int negative_domain) {
  ASSERT_FALSE(test::BinDir().empty());
  const std::string dir = test::MakeTempDir("replay");
  ASSERT_FALSE(dir.empty());
  SCOPED_TRACE(dds + ", files in " + dir);
  const std::string mcap = dir + "/run.mcap";
  Estimates recorded;
  Record(dir, dds, record_domain, &recorded);
  if (::testing::Test::HasFatalFailure()) return;

  const ReplayRun ok = ReplayIntoEstimators(dir, mcap, dds, replay_domain, kSensing, "20", "whole");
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
  ExpectSameEstimates(ok, recorded);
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

// With --security (label security, Cyclone DDS; domains 67-69): `record` with the recorder identity records a
// secured swarm, `replay` with the replay identity is the lockstep world of secured estimators (the
// same estimates, bit for bit), and the recorder identity cannot write: DDS Security refuses its
// writers, where an estimator identity's is accepted (so the refusal is the permissions', not a
// broken set-up).
TEST(SecuredReplay, RecordAndReplayWithTheirOwnIdentities) {
  ASSERT_FALSE(test::BinDir().empty());
  const std::string dir = test::MakeTempDir("replay-secured");
  ASSERT_FALSE(dir.empty());
  SCOPED_TRACE("files in " + dir);
  const std::string security = dir + "/security";
  const auto init = test::RunCommand(test::BinDir() + "/swarmtrack security init " + security +
                                     " --vehicles 5 --roles estimator,recorder,replay 2>&1");
  ASSERT_EQ(init.status, 0) << init.output;
  Estimates recorded;
  Record(dir, "fastdds", 67, &recorded);
  if (::testing::Test::HasFatalFailure()) return;

  // Replay's identity may publish the clock and the sensing topics, not what estimators publish.
  const auto forbidden = test::RunCommand(test::BinDir() + "/swarmtrack replay " + dir + "/run.mcap --security " +
                                          security + " --topics swarmtrack/consensus --domain 68 2>&1");
  EXPECT_EQ(forbidden.status, 2) << forbidden.output;
  EXPECT_NE(forbidden.output.find("swarmtrack/consensus"), std::string::npos) << forbidden.output;

  // The secured recorder first (it joins the secured swarm of replay and estimators), then the replay.
  const std::string secured_mcap = dir + "/secured.mcap";
  const pid_t recorder = test::Spawn({test::BinDir() + "/swarmtrack", "record", secured_mcap, "--security", security,
                                      "--dds", "cyclonedds", "--domain", "68", "--prefix", PrefixOf("secured"),
                                      "--vehicles", std::to_string(kVehicles), "--stats", dir + "/record-stats.json"},
                                     dir + "/record.log");
  ASSERT_GT(recorder, 0);
  const ReplayRun run =
      ReplayIntoEstimators(dir, dir + "/run.mcap", "cyclonedds", 68, kSensing, "20", "secured", security);
  EXPECT_EQ(test::WaitExit(recorder), 0) << test::ReadFile(dir + "/record.log");
  ASSERT_EQ(run.status, 0) << run.output;
  for (int s : run.estimator_status) EXPECT_EQ(s, 0) << "an estimator failed; logs in " << dir << "/secured";
  ExpectSameEstimates(run, recorded);

  // What the secured recorder got of the secured swarm: the ticks and estimates (all that came after
  // it matched; each equal to the original run's).
  recording::McapReader reader;
  ASSERT_TRUE(test::Ok(reader.Open(secured_mcap)));
  EXPECT_TRUE(reader.info().complete) << reader.info().incomplete_reason;
  const Estimates heard = RecordedEstimates(reader);
  EXPECT_GT(heard.size(), 0U) << test::ReadFile(dir + "/record.log");
  for (const auto& [key, numbers] : heard) {
    auto it = recorded.find(key);
    ASSERT_NE(it, recorded.end());
    EXPECT_TRUE(Same(numbers, it->second)) << "vehicle " << key.first << " step " << key.second;
  }
  const auto clock = reader.ChannelId("/swarmtrack/clock");
  ASSERT_TRUE(clock.has_value());
  EXPECT_GT(reader.statistics().channel_message_counts.at(*clock), 0U);

  // The recorder identity writes nothing but its lockstep acknowledgement: DDS Security refuses its
  // other writers (an estimator's acknowledgement, the clock); an estimator identity's consensus
  // writer is accepted.
  auto secured = [&](const std::string& role, const std::string& partition, std::uint32_t domain) {
    transport::TransportOptions o;
    o.domain_id = domain;
    o.topic_prefix = "refused/";
    o.name = "replay-test";
    o.security =
        transport::SecurityOptions{.files = transport::SecurityFilesIn(security, role, transport::Vendor::kCycloneDds),
                                   .writer_partition = partition};
    return transport::MakeTransport(transport::Vendor::kCycloneDds, o);
  };
  {
    auto recorder_t = secured("recorder", "recorder", 69);
    ASSERT_TRUE(recorder_t.ok()) << recorder_t.error().ToString();
    EXPECT_TRUE((*recorder_t)
                    ->CreateWriter<transport::StepDonePacket>({.topic = "swarmtrack/step_done/5", .qos = std::nullopt})
                    .ok())
        << "the recorder identity must get its acknowledgement writer";
    EXPECT_FALSE((*recorder_t)
                     ->CreateWriter<transport::StepDonePacket>({.topic = "swarmtrack/step_done/2", .qos = std::nullopt})
                     .ok())
        << "the recorder identity got an estimator's acknowledgement writer";
    EXPECT_FALSE((*recorder_t)->CreateWriter<transport::ClockTickPacket>().ok())
        << "the recorder identity got a writer";
    auto clock_reader = (*recorder_t)->CreateReader<transport::ClockTickPacket>();
    EXPECT_TRUE(clock_reader.ok()) << "the recorder identity may read: " << clock_reader.error().ToString();
  }
  auto estimator_t = secured("v0-estimator", "v0", 66);
  ASSERT_TRUE(estimator_t.ok()) << estimator_t.error().ToString();
  auto w = (*estimator_t)->CreateWriter<protocol::ConsensusPacket>();
  EXPECT_TRUE(w.ok()) << "an estimator identity must get its consensus writer: " << w.error().ToString();
}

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
    ASSERT_TRUE(test::Ok(w.Open(good, {})));
    const auto schema = w.AddSchema("swarmtrack.wire.Observation", "protobuf", "");
    ASSERT_TRUE(test::Ok(schema));
    const auto channel = w.AddChannel("/swarmtrack/observation/v0", "protobuf", *schema, {});
    ASSERT_TRUE(test::Ok(channel));
    const std::uint16_t ch = *channel;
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
      ASSERT_TRUE(test::Ok(w.Write(ch, static_cast<std::uint64_t>(k) * 50000000U, 1, o.SerializeAsString())));
    }
    ASSERT_TRUE(test::Ok(w.Close()));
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
