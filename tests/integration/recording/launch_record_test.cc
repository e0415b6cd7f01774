// `swarmtrack launch --record F` (domains 190, 191; the 60 s variant 192): the recorder, a DDS
// participant started by launch, gets every sample of every writer of the swarm (per writer, header
// sequence numbers 1..last without a gap, and every step's data), the file carries the derived
// channels of `simulate --record`, and `swarmtrack report F` equals launch's live report.
// SWARMTRACK_RECORD_DURATION_S sets the simulated duration (default 10 s; the `scale` label runs 60).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "swarmtrack/msg/System.pb.h"
#include "swarmtrack/recording/mcap.h"
#include "swarmtrack/report/report.h"
#include "swarmtrack/test_support/support.h"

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

void LaunchRecordsEverything(const std::string& dds, int domain) {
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
  const auto r = test::RunCommand(test::BinDir() + "/swarmtrack launch " + test::SourceDir() +
                                  "/scenarios/paper/tracking-eight.toml --quiet --dds " + dds + " --domain " +
                                  std::to_string(domain) + sets + " --record " + mcap + " --run-dir " + dir +
                                  "/run --json " + dir + "/launch.json");
  ASSERT_EQ(r.status, 0) << r.output;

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
      if (topic.rfind("swarmtrack/step_done/", 0) != 0) {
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

  // The file: complete, every step's data of every writer, the derived channels.
  recording::McapReader reader;
  std::string why;
  ASSERT_TRUE(reader.Open(mcap, &why)) << why;
  ASSERT_TRUE(reader.info().complete) << reader.info().incomplete_reason;
  auto count = [&](const std::string& topic) {
    const int c = reader.ChannelId(topic);
    if (c < 0) return std::uint64_t{0};
    auto it = reader.statistics().channel_message_counts.find(static_cast<std::uint16_t>(c));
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
  std::set<int> done_channels;
  for (const char* kind : {"1", "2", "3"})
    done_channels.insert(reader.ChannelId(std::string("/swarmtrack/step_done/") + kind));
  wire::StepDone d;
  for (const auto& m : reader.messages()) {
    if (!done_channels.count(m.channel_id)) continue;
    ASSERT_TRUE(d.ParseFromString(m.data));
    if (d.step() < total) acks[{d.vehicle(), d.process()}].insert(d.step());
    EXPECT_GT(m.publish_time_ns, 0U) << "no source timestamp";
  }
  EXPECT_EQ(acks.size(), 3 * n);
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

}  // namespace
}  // namespace swarmtrack
