// `swarmtrack launch --record F` (domains 190, 191; the 60 s variant 192): the recorder, a DDS
// participant started by launch, gets every sample of every writer of the swarm (per writer, header
// sequence numbers 1..last without a gap, and every step's data), the file carries the derived
// channels of `simulate --record`, and `swarmtrack report F` equals launch's live report.
// SWARMTRACK_RECORD_DURATION_S sets the simulated duration (default 10 s; the `scale` label runs 60).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "swarmtrack/msg/System.pb.h"
#include "swarmtrack/recording/mcap.h"
#include "swarmtrack/report/report.h"
#include "swarmtrack/test_support/result.h"
#include "swarmtrack/test_support/support.h"
#include "swarmtrack/transport/transport.h"

namespace swarmtrack {
namespace {

int DurationS() {
  const char* d = std::getenv("SWARMTRACK_RECORD_DURATION_S");
  return d != nullptr && std::atoi(d) > 0 ? std::atoi(d) : 10;
}
int DomainOffset() {
  const char* d = std::getenv("SWARMTRACK_RECORD_DOMAIN_OFFSET");
  return d != nullptr ? std::atoi(d) : 0;
}

/// Launches a recorded run and checks the recording; `security`: a `security init` directory (the
/// swarm and the recorder secured) or empty. *launch_json: launch's own report of the run.
void LaunchRecordsEverything(const std::string& dds, int domain, const std::string& security = "",
                             nlohmann::json* launch_json = nullptr, const std::string& extra = "") {
  ASSERT_FALSE(test::BinDir().empty());
  const std::string dir = test::MakeTempDir("launch-record");
  ASSERT_FALSE(dir.empty());
  constexpr int kVehicles = 5;
  const int duration = DurationS();
  const int steps = duration * 20;  // tracking-eight: dt 0.05 s
  SCOPED_TRACE(dds + ", " + std::to_string(duration) + " s, domain " + std::to_string(domain) + ", files in " + dir);
  const std::string sets = " --set vehicles=" + std::to_string(kVehicles) +
                           " --set duration_s=" + std::to_string(duration) +
                           " --set metrics.steady_after_s=" + std::to_string(duration / 2);
  const std::string mcap = dir + "/run.mcap";
  const auto r =
      test::RunCommand(test::BinDir() + "/swarmtrack launch " + test::SourceDir() +
                       "/scenarios/paper/tracking-eight.toml --quiet --dds " + dds + " --domain " +
                       std::to_string(domain) + sets + " --record " + mcap + " --run-dir " + dir + "/run --json " +
                       dir + "/launch.json" + (security.empty() ? std::string() : " --security " + security) + extra);
  ASSERT_EQ(r.status, 0) << r.output;
  if (launch_json != nullptr) {
    *launch_json = report::ReadJsonFile(dir + "/launch.json");
    // Consensus rounds that ended at the step budget (a loaded host) change the estimates.
    std::uint64_t timeouts = 0;
    for (int v = 0; v < kVehicles; ++v) {
      timeouts += report::ReadJsonFile(dir + "/run/counters-v" + std::to_string(v) + ".json")
                      .value("round_timeouts", std::uint64_t{0});
    }
    (*launch_json)["round_timeouts"] = timeouts;
  }

  // The recorder's own account, per topic and writer.
  const nlohmann::json stats = report::ReadJsonFile(dir + "/run/record-stats.json");
  ASSERT_TRUE(stats.is_object()) << "no record-stats.json";
  EXPECT_EQ(stats.value("missed", 1), 0);
  std::map<std::string, std::size_t> writers;
  for (const auto& t : stats["topics"]) {
    const std::string topic = t.value("topic", "");
    writers[topic] = t["writers"].size();
    for (const auto& w : t["writers"]) {
      SCOPED_TRACE(topic + ", sender " + std::to_string(w.value("sender", 0U)));
      EXPECT_EQ(w.value("missed", 1), 0);
      EXPECT_EQ(w.value("out_of_order", 1), 0);
      // A writer's samples from 1 to its last, except the step acknowledgements' start-up "ready"
      // repetitions that a transient-local keep-last-4 writer no longer held when the recorder
      // matched (they carry no step; every step's acknowledgement is checked in the file below).
      // Nor the heartbeats: best-effort, and a process's first beat goes out before discovery.
      if (topic.rfind("swarmtrack/step_done/", 0) != 0 && topic != "swarmtrack/heartbeat") {
        EXPECT_EQ(w.value("first_sequence", 0), 1);
        EXPECT_EQ(w.value("received", 0), w.value("last_sequence", -1));
      }
    }
  }
  const std::size_t n = kVehicles;
  EXPECT_EQ(writers["swarmtrack/consensus"], n);
  EXPECT_EQ(writers["swarmtrack/vehicle_state"], n);
  EXPECT_EQ(writers["swarmtrack/setpoint"], n);
  EXPECT_EQ(writers["swarmtrack/target_estimate"], n);
  EXPECT_EQ(writers["swarmtrack/ground_truth"], 1U);
  for (const char* kind : {"1", "2", "3"}) EXPECT_EQ(writers[std::string("swarmtrack/step_done/") + kind], n);
  EXPECT_EQ(writers["swarmtrack/heartbeat"], 3 * n + 1) << "every process's heartbeat writer (world, 3 per vehicle)";
  // Nothing but the genuine writers: none of a topic's samples failed the sender binding or validation.
  for (const auto& t : stats["topics"]) EXPECT_EQ(t.value("rejected", 1), 0) << t.value("topic", "");

  // The file: complete, every step's data of every writer, the derived channels.
  recording::McapReader reader;
  ASSERT_TRUE(test::Ok(reader.Open(mcap)));
  ASSERT_TRUE(reader.info().complete) << reader.info().incomplete_reason;
  auto count = [&](const std::string& topic) {
    const auto c = reader.ChannelId(topic);
    if (!c) return std::uint64_t{0};
    auto it = reader.statistics().channel_message_counts.find(*c);
    return it == reader.statistics().channel_message_counts.end() ? std::uint64_t{0} : it->second;
  };
  const auto total = static_cast<std::uint64_t>(steps);
  EXPECT_EQ(count("/swarmtrack/ground_truth"), total);
  EXPECT_EQ(count("/swarmtrack/vehicle_state"), n * total);
  EXPECT_EQ(count("/swarmtrack/setpoint"), n * total);
  EXPECT_EQ(count("/swarmtrack/target_estimate"), n * total);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(count("/swarmtrack/observation/v" + std::to_string(i)), total);
    EXPECT_EQ(count("/swarmtrack/target_estimate/v" + std::to_string(i)), total);
  }
  EXPECT_GE(count("/swarmtrack/consensus"), n * total);
  EXPECT_EQ(count("/scene"), total);
  EXPECT_EQ(count("/tf"), total);
  EXPECT_EQ(count("/metrics"), total);
  EXPECT_GT(count("/log"), 0U);
  // Every process acknowledged every step, and the recorder has each acknowledgement.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::set<std::uint64_t>> acks;
  std::set<std::uint16_t> done_channels;
  for (const char* kind : {"1", "2", "3"}) {
    if (const auto c = reader.ChannelId(std::string("/swarmtrack/step_done/") + kind)) done_channels.insert(*c);
  }
  wire::StepDone d;
  for (const auto& m : reader.messages()) {
    if (!done_channels.count(m.channel_id)) continue;
    ASSERT_TRUE(d.ParseFromString(m.data));
    if (d.step() < total) acks[{d.vehicle(), d.process()}].insert(d.step());
    EXPECT_GT(m.publish_time_ns, 0U) << "no source timestamp";
  }
  EXPECT_EQ(acks.size(), 3 * n);
  // Heartbeats: every process's (about 1 Hz and one when it stops), each one's uptime, last
  // completed step and samples sent never going back, the last step at most the run's last.
  const auto hb_channel = reader.ChannelId("/swarmtrack/heartbeat");
  std::map<std::pair<std::uint32_t, std::uint32_t>, wire::Heartbeat> last_beat;
  wire::Heartbeat hb;
  for (const auto& m : reader.messages()) {
    if (m.channel_id != hb_channel) continue;
    ASSERT_TRUE(hb.ParseFromString(m.data));
    const auto key = std::make_pair(hb.vehicle(), hb.process());
    EXPECT_LE(hb.state(), 3U) << "starting, running or stopping";
    if (hb.last_step() != ~std::uint64_t{0}) {
      EXPECT_LT(hb.last_step(), total);
    }
    if (auto it = last_beat.find(key); it != last_beat.end()) {
      EXPECT_GE(hb.uptime_ns(), it->second.uptime_ns());
      if (it->second.last_step() != ~std::uint64_t{0}) {
        EXPECT_GE(hb.last_step(), it->second.last_step());
      }
      EXPECT_GE(hb.messages_sent(), it->second.messages_sent());
    }
    last_beat[key] = hb;
  }
  EXPECT_EQ(last_beat.size(), 3 * n + 1) << "a heartbeat of every process";
  // The beat a process sends when it stops: after every step, with what it received. Best-effort:
  // one may be lost (a mixed run lost one of 16 once), so not every process's last beat is it.
  std::size_t stopping = 0;
  for (const auto& [key, beat] : last_beat) {
    if (beat.state() != 3U) continue;
    ++stopping;
    SCOPED_TRACE("heartbeat of vehicle " + std::to_string(key.first) + " process " + std::to_string(key.second));
    EXPECT_EQ(beat.last_step(), total - 1);
    EXPECT_GT(beat.messages_received(), 0U);
    EXPECT_GT(beat.messages_sent(), 0U);
  }
  EXPECT_GT(stopping, 0U) << "no process's stopping beat was recorded";
  for (const auto& [who, s] : acks) EXPECT_EQ(s.size(), total) << "vehicle " << who.first << " process " << who.second;

  // swarmtrack report on the file equals launch's live report (but wall time and radio counters,
  // which the recorder does not see).
  const auto rep = test::RunCommand(test::BinDir() + "/swarmtrack report " + mcap + " --json " + dir + "/report.json");
  ASSERT_EQ(rep.status, 0) << rep.output;
  const nlohmann::json live = report::ReadJsonFile(dir + "/launch.json");
  const nlohmann::json rec = report::ReadJsonFile(dir + "/report.json");
  ASSERT_TRUE(live.is_object() && rec.is_object());
  for (const char* key : {"rmse_m", "converged_fraction", "convergence_time_s", "steady_state_time_s"}) {
    ASSERT_TRUE(live.contains(key) && rec.contains(key)) << key;
    if (live[key].is_number()) {
      EXPECT_DOUBLE_EQ(rec[key].get<double>(), live[key].get<double>()) << key;
    } else {
      EXPECT_EQ(rec[key], live[key]) << key;
    }
  }
  EXPECT_EQ(rec.value("vehicles", 0), kVehicles);
  EXPECT_EQ(rec.value("scenario", ""), live.value("scenario", "?"));
  ASSERT_EQ(rec["per_run"].size(), 1U);
  EXPECT_EQ(rec["per_run"][0]["rmse_m"], live["per_run"][0]["rmse_m"]);
}

TEST(LaunchRecord, CycloneDdsSwarmRecordedWholeAndReportEqualsLive) {
  LaunchRecordsEverything("cyclonedds", 190 + DomainOffset());
}

// The world and so the recorder on Fast DDS, odd vehicles on Cyclone DDS: a recorder reads both vendors.
// Once skipped as a known failure (one StepDone sample of a Cyclone writer never reached the Fast
// DDS recorder). A capture showed Cyclone writers giving a late-matched reader only their last
// sample (Cyclone's durability-service history, keep-last 1 by default, not the writer's history);
// the transport now sets it to the writer's history (transport_endpoint_options_test,
// LateReaderGetsTheTransientLocalHistory).
TEST(LaunchRecord, MixedSwarmRecordedWholeAndReportEqualsLive) { LaunchRecordsEverything("mixed", 191); }

// `launch --record --security` (label security; Cyclone DDS, domains 213-215): the recorder, with
// its own identity `recorder`, is a lockstep participant of the secured swarm. Its permissions grant
// its step acknowledgement (swarmtrack/step_done/5) and nothing else, and the world accepts that
// acknowledgement only with the world's sender id from the recorder's authenticated partition.
// The secured recording misses nothing, and the secured run's figures equal the unsecured run's.
// Fails with security off: the recorder identity would get every writer below.
TEST(SecuredLaunchRecord, RecordsWholeAndFiguresEqualTheUnsecuredRun) {
  ASSERT_FALSE(test::BinDir().empty());
  const std::string dir = test::MakeTempDir("launch-record-secured");
  ASSERT_FALSE(dir.empty());
  const std::string security = dir + "/security";
  const auto init = test::RunCommand(test::BinDir() + "/swarmtrack security init " + security +
                                     " --vehicles 5 --roles world,recorder,sensing,estimator,control 2>&1");
  ASSERT_EQ(init.status, 0) << init.output;

  // What the recorder identity may write: its acknowledgement, nothing else, on both vendors (one
  // participant at a time: Cyclone keeps one security context per domain and process).
  for (transport::Vendor v : {transport::Vendor::kCycloneDds, transport::Vendor::kFastDds}) {
    SCOPED_TRACE(transport::ToString(v));
    transport::TransportOptions o;
    o.domain_id = 215;
    o.topic_prefix = "refused/";
    o.name = "launch-record-test";
    o.security = transport::SecurityOptions{.files = transport::SecurityFilesIn(security, "recorder", v),
                                            .writer_partition = "recorder"};
    {
      auto t = transport::MakeTransport(v, o);
      ASSERT_TRUE(t.ok()) << t.error().ToString();
      auto ack =
          (*t)->CreateWriter<transport::StepDonePacket>({.topic = "swarmtrack/step_done/5", .qos = std::nullopt});
      EXPECT_TRUE(ack.ok()) << "the recorder identity must get its acknowledgement writer: "
                            << (ack.ok() ? "" : ack.error().ToString());
      for (const char* kind : {"1", "2", "3"}) {
        EXPECT_FALSE((*t)->CreateWriter<transport::StepDonePacket>(
                             {.topic = std::string("swarmtrack/step_done/") + kind, .qos = std::nullopt})
                         .ok())
            << "the recorder identity got a step_done/" << kind << " writer";
      }
      EXPECT_FALSE((*t)->CreateWriter<transport::ClockTickPacket>().ok()) << "the recorder identity got a clock writer";
      EXPECT_FALSE((*t)->CreateWriter<transport::GroundTruthPacket>().ok()) << "... a ground truth writer";
      EXPECT_FALSE((*t)->CreateWriter<transport::SetpointPacket>().ok()) << "... a setpoint writer";
      EXPECT_FALSE((*t)->CreateWriter<protocol::ConsensusPacket>().ok()) << "... a consensus writer";
      EXPECT_FALSE((*t)->CreateWriter<protocol::TargetEstimatePacket>().ok()) << "... an estimate writer";
      EXPECT_FALSE((*t)->CreateWriter<protocol::VehicleStatePacket>().ok()) << "... a vehicle state writer";
    }
    // Its acknowledgement in another partition (the world's) is refused too.
    o.security->writer_partition = "world";
    auto t2 = transport::MakeTransport(v, o);
    if (t2.ok()) {
      EXPECT_FALSE(
          (*t2)->CreateWriter<transport::StepDonePacket>({.topic = "swarmtrack/step_done/5", .qos = std::nullopt}).ok())
          << "the recorder identity got a writer in the world's partition";
    }
  }

  // A lockstep run's estimates are deterministic while every consensus round completes; the
  // step budget (half the lease) is 5 s here so that a loaded host's slow step (secured: ~3x the
  // CPU per step) does not end a round early. Seen with the default 2 s lease at load 13: 6 round
  // timeouts and an RMSE 0.1 % off. Seen once more at load ~15 with no round timeout: estimates
  // apart from step 1 on (RMSE 0.27414 against 0.27337 m), an open timing dependence of the
  // services' start that security does not cause (a rerun of the same secured launch, with and
  // without the recorder, gave 0.27337 m). So the secured launch is tried up to 3 times for equal
  // figures; every attempt must record the whole run, and the attempts are printed.
  const std::string lease = " --lease 10";
  nlohmann::json plain;
  {
    SCOPED_TRACE("unsecured");
    LaunchRecordsEverything("cyclonedds", 213, "", &plain, lease);
  }
  if (::testing::Test::HasFatalFailure()) return;
  EXPECT_EQ(plain.value("round_timeouts", 1U), 0U) << "a consensus round timed out (host overloaded?)";
  const char* keys[] = {"rmse_m", "converged_fraction", "convergence_time_s", "steady_state_time_s"};
  for (const char* key : keys) ASSERT_TRUE(plain.contains(key)) << key;
  nlohmann::json secured;
  bool equal = false;
  for (int attempt = 1; attempt <= 3 && !equal; ++attempt) {
    SCOPED_TRACE("secured, attempt " + std::to_string(attempt));
    LaunchRecordsEverything("cyclonedds", 214, security, &secured, lease);
    if (::testing::Test::HasFatalFailure()) return;
    equal = true;
    for (const char* key : keys) equal = equal && secured.contains(key) && secured[key] == plain[key];
    std::cout << "[ attempt " << attempt << " ] rmse unsecured " << plain["rmse_m"] << " m, secured "
              << secured["rmse_m"] << " m, round timeouts " << secured.value("round_timeouts", 0U) << "\n";
  }
  for (const char* key : keys) {
    EXPECT_EQ(secured[key], plain[key]) << key << ": secured " << secured[key] << ", unsecured " << plain[key];
  }
  EXPECT_EQ(secured["per_run"][0]["rmse_m"], plain["per_run"][0]["rmse_m"]);
  std::cout << "[ figures ] rmse unsecured " << plain["rmse_m"] << " m, secured " << secured["rmse_m"] << " m\n";
}

}  // namespace
}  // namespace swarmtrack
