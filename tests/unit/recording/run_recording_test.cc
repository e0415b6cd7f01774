// A simulated run recorded as MCAP (RunRecorder), then the run report recomputed from the file
// alone (ReportFromRecording) equals the live report, key for key (but wall time).

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "foxglove/SceneUpdate.pb.h"
#include "swarmtrack/msg/Estimation.pb.h"
#include "swarmtrack/recording/run_recorder.h"
#include "swarmtrack/recording/run_report.h"
#include "swarmtrack/report/report.h"
#include "swarmtrack/sim/monte_carlo.h"
#include "swarmtrack/test_support/result.h"

namespace swarmtrack::recording {
namespace {

std::string SourceDir() {
  const char* dir = std::getenv("SWARMTRACK_SOURCE_DIR");
  return dir != nullptr ? dir : SWARMTRACK_TEST_SOURCE_DIR;
}

struct Case {
  std::string scenario;
  std::vector<std::string> sets;
};

class RecordedReport : public ::testing::TestWithParam<Case> {};

TEST_P(RecordedReport, EqualsTheLiveReport) {
  const Case c = GetParam();
  const std::string path = SourceDir() + "/scenarios/paper/" + c.scenario;
  const auto loaded = scenario::LoadScenarioWithSets(path, c.sets);
  ASSERT_TRUE(test::Ok(loaded));
  const scenario::Scenario& sc = *loaded;
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  RunInfo info;
  info.scenario_path = path;
  info.scenario_toml = text.str();
  info.sets = c.sets;
  info.seed = sc.seed;
  info.command = "simulate";
  const std::string out = (std::filesystem::temp_directory_path() /
                           ("swarmtrack-run-" + std::to_string(::getpid()) + "-" + sc.name + ".mcap"))
                              .string();
  RunRecorder recorder;
  ASSERT_TRUE(test::Ok(recorder.Open(out, sc, info, WriterOptions{})));
  sim::BatchOptions options;
  options.runs = 1;
  options.seed = sc.seed;
  options.first_run_observer = &recorder;
  std::cout << "scenario " << c.scenario << ", seed " << sc.seed << "\n";
  const sim::BatchReport live = sim::RunBatch(sc, options);
  ASSERT_TRUE(test::Ok(recorder.Close()));

  McapReader reader;
  ASSERT_TRUE(test::Ok(reader.Open(out)));
  ASSERT_TRUE(reader.info().complete) << reader.info().incomplete_reason;
  const auto recorded = ReportFromRecording(reader);
  ASSERT_TRUE(test::Ok(recorded));
  const RecordedRun& run = *recorded;
  nlohmann::json a = report::ToJson(live);
  nlohmann::json b = report::ToJson(run.report);
  for (auto* j : {&a, &b}) {
    j->erase("wall_s");
    j->erase("speed_x_realtime");
  }
  EXPECT_EQ(a.dump(2), b.dump(2));
  EXPECT_TRUE(std::isfinite(live.rmse_m) || c.scenario.find("rendezvous") != std::string::npos);
  EXPECT_EQ(run.errors.time_s.size(), sc.steps());

  // The file carries what a viewer shows: one scene per step with every vehicle, and the wire
  // consensus packets of every round.
  const auto scene = reader.ChannelId("/scene");
  const auto consensus = reader.ChannelId("/swarmtrack/consensus");
  ASSERT_TRUE(scene.has_value());
  ASSERT_TRUE(consensus.has_value());
  EXPECT_EQ(reader.statistics().channel_message_counts.at(*scene), sc.steps());
  EXPECT_GE(reader.statistics().channel_message_counts.at(*consensus),
            sc.steps() * static_cast<std::uint64_t>(sc.vehicles));
  for (const auto& m : reader.messages()) {
    if (m.channel_id != scene) continue;
    foxglove::SceneUpdate u;
    ASSERT_TRUE(u.ParseFromString(m.data));
    EXPECT_EQ(u.entities_size(), sc.vehicles + 2);  // vehicles, target, radio links
    break;
  }
  const double minutes = static_cast<double>(sc.steps()) * sc.dt_s / 60.0;
  std::cout << "recording: " << reader.info().file_size << " bytes, " << reader.statistics().message_count
            << " messages, " << static_cast<double>(reader.info().file_size) / (minutes * sc.vehicles) / 1024.0
            << " KiB per vehicle-minute\n";
  std::filesystem::remove(out);
}

INSTANTIATE_TEST_SUITE_P(Scenarios, RecordedReport,
                         ::testing::Values(Case{"tracking-eight.toml", {"duration_s=12", "metrics.steady_after_s=4"}},
                                           Case{"rendezvous-static.toml",
                                                {"duration_s=150", "metrics.steady_after_s=100"}}),
                         [](const auto& param_info) {
                           std::string n = param_info.param.scenario.substr(0, param_info.param.scenario.find('.'));
                           for (auto& ch : n) {
                             if (ch == '-') ch = '_';
                           }
                           return n;
                         });

TEST(RecordedReport, MissingTopicIsAClearError) {
  const std::string out =
      (std::filesystem::temp_directory_path() / ("swarmtrack-empty-" + std::to_string(::getpid()) + ".mcap")).string();
  McapWriter w;
  ASSERT_TRUE(test::Ok(w.Open(out, WriterOptions{})));
  ASSERT_TRUE(test::Ok(w.Close()));
  McapReader reader;
  ASSERT_TRUE(test::Ok(reader.Open(out)));
  const auto run = ReportFromRecording(reader);
  ASSERT_FALSE(run.ok());
  EXPECT_EQ(run.error().source, "recording");
  EXPECT_EQ(run.error().code, static_cast<int>(ErrorCode::kIncomplete));
  EXPECT_NE(run.error().message.find("/run_info"), std::string::npos) << run.error().message;
  std::filesystem::remove(out);
}

}  // namespace
}  // namespace swarmtrack::recording
