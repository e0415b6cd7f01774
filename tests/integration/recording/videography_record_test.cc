// Recording the third paper's flights (videography drones): `swarmtrack simulate --record` and
// `swarmtrack launch --record` (domains 227, 228) of the overlap scenario's first 20 s write MCAP
// files with the same channels (the videography wire topics as Protobuf with embedded schemas, the
// 3D scene, /tf, /metrics, /log, /run_info), `swarmtrack report FILE` on each gives the live report
// (simulate's keys), the DDS recorder misses no sample of any writer, and the MCAP reference reader
// (@mcap/core, Node) parses the files and decodes every message with the schemas in them.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "foxglove/SceneUpdate.pb.h"
#include "swarmtrack/msg/Videography.pb.h"
#include "swarmtrack/recording/mcap.h"
#include "swarmtrack/report/report.h"
#include "swarmtrack/test_support/result.h"
#include "swarmtrack/test_support/support.h"
#include "swarmtrack/viz/Videography.pb.h"

namespace swarmtrack {
namespace {

// 20 s of the lap (200 control steps, 201 observations; shot 1 filmed from 17 s), 4 iterations as
// in videography_launch_test.
const char* kSets = " --set mpc.max_iterations=4 --duration 20";
constexpr std::size_t kSteps = 201;
constexpr std::size_t kDrones = 2;

std::map<std::string, std::size_t> Counts(const recording::McapReader& r) {
  std::map<std::string, std::size_t> n;
  for (const auto& m : r.messages()) ++n[r.channels().at(m.channel_id).topic];
  return n;
}
std::map<std::string, std::string> Schemas(const recording::McapReader& r) {
  std::map<std::string, std::string> s;
  for (const auto& [id, c] : r.channels()) {
    auto it = r.schemas().find(c.schema_id);
    s[c.topic] = it == r.schemas().end() ? std::string("(none: ") + c.message_encoding + ")" : it->second.name;
  }
  return s;
}

/// The keys of simulate's videography report that a recording reproduces exactly (not wall time,
/// speed, the file or who recorded it).
nlohmann::json Deterministic(nlohmann::json j, bool with_solve_times) {
  nlohmann::json out;
  for (const char* k : {"scenario", "source", "runs", "seed", "drones", "shots", "min_separation_m",
                        "min_obstacle_clearance_m", "mpc_budget_cuts", "mpc_budget", "mpc_solves", "mpc_failures"}) {
    if (j.contains(k)) out[k] = j[k];
  }
  if (with_solve_times) {
    for (const char* k : {"mpc_solve_ms_median", "mpc_solve_ms_max", "mpc_solve_cpu_ms_median"}) out[k] = j[k];
  }
  return out;
}

class VideographyRecording : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = test::MakeTempDir("videography-record");
    scenario_ = test::SourceDir() + "/scenarios/videography/overlap-team.toml";
    sim_ = test::RunCommand(test::BinDir() + "/swarmtrack simulate " + scenario_ + kSets + " --quiet --record " + dir_ +
                            "/simulate.mcap --json " + dir_ + "/simulate.json");
  }
  void SetUp() override {
    ASSERT_FALSE(dir_.empty());
    ASSERT_EQ(sim_.status, 0) << sim_.output;
  }
  static std::string dir_, scenario_;
  static test::CommandResult sim_;
};
std::string VideographyRecording::dir_, VideographyRecording::scenario_;
test::CommandResult VideographyRecording::sim_;

TEST_F(VideographyRecording, SimulateRecordsEveryStepAndTheReportFromTheFileIsTheLiveOne) {
  recording::McapReader r;
  ASSERT_TRUE(test::Ok(r.Open(dir_ + "/simulate.mcap")));
  EXPECT_TRUE(r.info().complete) << r.info().incomplete_reason;
  const auto n = Counts(r);
  const auto schemas = Schemas(r);
  EXPECT_EQ(schemas.at("/swarmtrack/videography/assignment"), "swarmtrack.wire.ShotAssignment");
  EXPECT_EQ(schemas.at("/swarmtrack/videography/trajectory"), "swarmtrack.wire.PredictedTrajectory");
  EXPECT_EQ(schemas.at("/swarmtrack/videography/target"), "swarmtrack.wire.FilmedTarget");
  EXPECT_EQ(schemas.at("/swarmtrack/videography/target_prediction"), "swarmtrack.wire.TargetPrediction");
  EXPECT_EQ(schemas.at("/scene"), "foxglove.SceneUpdate");
  EXPECT_EQ(schemas.at("/tf"), "foxglove.FrameTransforms");
  EXPECT_EQ(schemas.at("/metrics"), "swarmtrack.viz.VideographyMetrics");
  EXPECT_EQ(schemas.at("/log"), "foxglove.Log");
  EXPECT_EQ(n.at("/swarmtrack/videography/assignment"), 1U);
  EXPECT_EQ(n.at("/swarmtrack/videography/target"), kSteps);
  EXPECT_EQ(n.at("/swarmtrack/videography/trajectory"), kDrones * kSteps);
  EXPECT_EQ(n.at("/swarmtrack/videography/target_prediction"), kDrones * kSteps);  // each drone's sensing
  EXPECT_EQ(n.at("/scene"), kSteps);
  EXPECT_EQ(n.at("/tf"), kSteps);
  EXPECT_EQ(n.at("/metrics"), kSteps);
  EXPECT_GE(n.at("/log"), 4U);  // start, assignment, shot 1 starts, end
  EXPECT_EQ(n.at("/run_info"), 2U);

  // What the 3D panel gets at step 50: the obstacles, the car, each drone with a camera frustum
  // (8 segments from the gimbal's direction), its predicted trajectory (N + 1 points) and x̃.
  const auto scene_ch = r.ChannelId("/scene"), metrics_ch = r.ChannelId("/metrics");
  std::size_t k = 0;
  bool checked = false, plotted = false;
  for (const auto& m : r.messages()) {
    if (m.channel_id == metrics_ch && !plotted) {
      viz::VideographyMetrics vm;
      ASSERT_TRUE(vm.ParseFromString(m.data));
      ASSERT_EQ(vm.drones_size(), static_cast<int>(kDrones));
      plotted = true;
    }
    if (m.channel_id != scene_ch || k++ != 50) continue;
    foxglove::SceneUpdate s;
    ASSERT_TRUE(s.ParseFromString(m.data));
    std::map<std::string, const foxglove::SceneEntity*> by_id;
    for (const auto& e : s.entities()) by_id[e.id()] = &e;
    ASSERT_TRUE(by_id.count("car") && by_id.count("obstacle/1") && by_id.count("drone/1") && by_id.count("drone/2"))
        << s.DebugString().substr(0, 2000);
    EXPECT_EQ(by_id["car"]->cubes_size(), 1);
    EXPECT_EQ(by_id["obstacle/1"]->spheres_size(), 1);
    for (const char* d : {"drone/1", "drone/2"}) {
      const foxglove::SceneEntity& e = *by_id[d];
      EXPECT_EQ(e.frame_id(), "world");
      ASSERT_GE(e.lines_size(), 3) << d << ": frustum, prediction, x̃";
      EXPECT_EQ(e.lines(0).type(), foxglove::LinePrimitive::LINE_LIST);
      EXPECT_EQ(e.lines(0).points_size(), 16) << d << ": frustum";
      EXPECT_EQ(e.lines(1).points_size(), 21) << d << ": prediction x_k..x_{k+20}";
      // The frustum's apex is the drone: the body sphere's position.
      EXPECT_NEAR(e.lines(0).points(0).x(), e.spheres(0).pose().position().x(), 1e-12);
    }
    checked = true;
  }
  EXPECT_TRUE(checked && plotted);

  // While drone 1 films shot 1 (from 17 s; step 190 = 19 s) its camera looks at the car: the
  // frustum's axis (apex to the far rectangle's centre: the gimbal's direction) points at the car
  // within 10° (the shot puts the car near the image centre; 2.8° in this run).
  k = 0;
  bool looked = false;
  for (const auto& m : r.messages()) {
    if (m.channel_id != scene_ch || k++ != 190) continue;
    foxglove::SceneUpdate s;
    ASSERT_TRUE(s.ParseFromString(m.data));
    const foxglove::SceneEntity *car = nullptr, *drone = nullptr;
    for (const auto& e : s.entities()) {
      if (e.id() == "car") car = &e;
      if (e.id() == "drone/1") drone = &e;
    }
    ASSERT_TRUE(car != nullptr && drone != nullptr);
    ASSERT_EQ(drone->metadata_size(), 1);
    EXPECT_EQ(drone->metadata(0).value(), "1") << "drone 1 films shot 1 at 19 s";
    const auto& f = drone->lines(0);
    const auto& apex = f.points(0);
    double axis[3] = {0, 0, 0};
    for (int c = 0; c < 4; ++c) {
      axis[0] += (f.points(4 * c + 1).x() - apex.x()) / 4;
      axis[1] += (f.points(4 * c + 1).y() - apex.y()) / 4;
      axis[2] += (f.points(4 * c + 1).z() - apex.z()) / 4;
    }
    const auto& cp = car->cubes(0).pose().position();
    const double to[3] = {cp.x() - apex.x(), cp.y() - apex.y(), cp.z() - apex.z()};
    const double dot = axis[0] * to[0] + axis[1] * to[1] + axis[2] * to[2];
    const double na = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
    const double nt = std::sqrt(to[0] * to[0] + to[1] * to[1] + to[2] * to[2]);
    const double angle_deg = std::acos(std::min(1.0, dot / (na * nt))) * 180.0 / 3.141592653589793;
    EXPECT_LT(angle_deg, 10.0) << "the frustum does not point at the car";
    std::cout << "step 190: drone 1's frustum axis " << angle_deg << " deg from the car\n";
    looked = true;
  }
  EXPECT_TRUE(looked);

  const auto rep = test::RunCommand(test::BinDir() + "/swarmtrack report " + dir_ + "/simulate.mcap --json " + dir_ +
                                    "/simulate-report.json");
  ASSERT_EQ(rep.status, 0) << rep.output;
  const nlohmann::json live = report::ReadJsonFile(dir_ + "/simulate.json");
  const nlohmann::json recorded = report::ReadJsonFile(dir_ + "/simulate-report.json");
  ASSERT_TRUE(live.contains("shots") && live["shots"].size() >= 1) << live.dump(2);
  EXPECT_EQ(Deterministic(recorded, true).dump(2), Deterministic(live, true).dump(2));
  // Every key of simulate's report is there (the same JSON keys).
  for (const auto& [key, value] : live.items()) EXPECT_TRUE(recorded.contains(key)) << key;
}

TEST_F(VideographyRecording, ACutFileIsAnErrorNamingTheMissingStep) {
  const std::string bytes = test::ReadFile(dir_ + "/simulate.mcap");
  ASSERT_GT(bytes.size(), 1000U);
  recording::McapReader r;
  // A recording without its last steps (the flight's stop never recorded) is not a report.
  ASSERT_TRUE(test::Ok(r.Open(dir_ + "/simulate.mcap")));
  recording::McapWriter w;
  ASSERT_TRUE(test::Ok(w.Open(dir_ + "/short.mcap", {})));
  std::map<std::uint16_t, std::uint16_t> schema, channel;
  for (const auto& [id, s] : r.schemas()) {
    const auto added = w.AddSchema(s.name, s.encoding, s.data);
    ASSERT_TRUE(test::Ok(added));
    schema[id] = *added;
  }
  for (const auto& [id, c] : r.channels()) {
    const auto added =
        w.AddChannel(c.topic, c.message_encoding, c.schema_id == 0 ? 0 : schema[c.schema_id], c.metadata);
    ASSERT_TRUE(test::Ok(added));
    channel[id] = *added;
  }
  for (const auto& m : r.messages()) {
    if (m.log_time_ns > 6'000'000'000ULL) continue;
    ASSERT_TRUE(test::Ok(w.Write(channel[m.channel_id], m.log_time_ns, m.publish_time_ns, m.data)));
  }
  ASSERT_TRUE(test::Ok(w.Close()));
  const auto rep = test::RunCommand(test::BinDir() + "/swarmtrack report " + dir_ + "/short.mcap");
  EXPECT_EQ(rep.status, 1) << rep.output;
  EXPECT_NE(rep.output.find("stop not set"), std::string::npos) << rep.output;
}

TEST_F(VideographyRecording, TheReferenceReaderParsesAndDecodesTheFile) {
  const std::string check = test::SourceDir() + "/tests/tools/mcap-check";
  if (test::RunCommand("command -v node").status != 0) GTEST_SKIP() << "node is not installed";
  if (test::RunCommand("test -d " + check + "/node_modules/@mcap/core -a -d " + check + "/node_modules/protobufjs")
          .status != 0) {
    GTEST_SKIP() << check << "/node_modules lacks @mcap/core or protobufjs (run: bash " << check << "/install.sh)";
  }
  std::string args;
  for (const char* t :
       {"/swarmtrack/videography/assignment", "/swarmtrack/videography/trajectory", "/swarmtrack/videography/target",
        "/swarmtrack/videography/target_prediction", "/scene", "/tf", "/metrics", "/log", "/run_info"})
    args += std::string(" --expect-topic ") + t;
  for (const char* s : {"swarmtrack.wire.ShotAssignment", "swarmtrack.wire.PredictedTrajectory",
                        "swarmtrack.wire.FilmedTarget", "foxglove.SceneUpdate", "swarmtrack.viz.VideographyMetrics"})
    args += std::string(" --expect-schema ") + s;
  const auto r = test::RunCommand("node " + check + "/check.js " + dir_ + "/simulate.mcap" + args);
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output, nullptr, false);
  ASSERT_TRUE(j.is_object() && j.value("ok", false)) << r.output;
  EXPECT_EQ(j["decoded"], j["messages"]) << "every message decoded with the schema in the file";
  const auto& a = j["samples"]["/swarmtrack/videography/assignment"];
  EXPECT_EQ(a.value("drones", 0), 2) << a.dump();
  EXPECT_GE(a["entries"].size(), 1U) << a.dump();
  const auto& tr = j["samples"]["/swarmtrack/videography/trajectory"];
  EXPECT_EQ(tr["state"].size(), 6U) << tr.dump();
}

// launch --record on one vendor and mixed: the recorder misses nothing, its file has the channels
// of simulate's (side by side in a viewer), and its report equals simulate's and launch's.
class VideographyLaunchRecording : public VideographyRecording,
                                   public ::testing::WithParamInterface<std::pair<const char*, int>> {};

TEST_P(VideographyLaunchRecording, RecordsEverySampleAndReportsTheLiveReport) {
  const auto [dds, domain] = GetParam();
  const std::string tag = dir_ + "/" + dds;
  const auto r = test::RunCommand(test::BinDir() + "/swarmtrack launch " + scenario_ + kSets + " --dds " + dds +
                                  " --domain " + std::to_string(domain) + " --record " + tag + ".mcap --run-dir " +
                                  tag + "-run --json " + tag + ".json");
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json stats = report::ReadJsonFile(tag + "-run/record-stats.json");
  ASSERT_TRUE(stats.is_object()) << "no record-stats.json";
  EXPECT_EQ(stats.value("missed", 1), 0) << stats.dump(2);
  EXPECT_EQ(stats.value("missed_before_first", 1), 0) << stats.dump(2);
  EXPECT_EQ(stats.value("steps", std::size_t{0}), kSteps);
  std::map<std::string, std::size_t> writers;
  for (const auto& t : stats["topics"]) {
    writers[t.value("topic", "")] = t["writers"].size();
    for (const auto& w : t["writers"]) {
      SCOPED_TRACE(t.value("topic", "") + ", sender " + std::to_string(w.value("sender", 0U)));
      EXPECT_EQ(w.value("first_sequence", 0), 1);
      EXPECT_EQ(w.value("last_sequence", 0), w.value("received", 1));
      EXPECT_EQ(w.value("out_of_order", 1), 0);
    }
  }
  EXPECT_EQ(writers["swarmtrack/videography/assignment"], 1U);
  EXPECT_EQ(writers["swarmtrack/videography/target"], 1U);
  EXPECT_EQ(writers["swarmtrack/videography/trajectory"], kDrones);
  EXPECT_EQ(writers["swarmtrack/videography/target_prediction"], kDrones);  // one sensing process per drone

  recording::McapReader sim, dist;
  ASSERT_TRUE(test::Ok(sim.Open(dir_ + "/simulate.mcap")));
  ASSERT_TRUE(test::Ok(dist.Open(tag + ".mcap")));
  EXPECT_TRUE(dist.info().complete) << dist.info().incomplete_reason;
  // The same channels and schemas, the same number of messages on each but /log.
  EXPECT_EQ(Schemas(dist), Schemas(sim));
  auto ns = Counts(sim), nd = Counts(dist);
  ns.erase("/log");
  nd.erase("/log");
  EXPECT_EQ(nd, ns);
  // Source timestamps from DDS as publish times.
  const auto tch = dist.ChannelId("/swarmtrack/videography/trajectory");
  ASSERT_TRUE(tch.has_value());
  EXPECT_EQ(dist.channels().at(*tch).metadata.count("dds_topic"), 1U);
  std::size_t stamped = 0;
  for (const auto& m : dist.messages()) stamped += m.channel_id == tch && m.publish_time_ns > 1'000'000'000'000ULL;
  EXPECT_EQ(stamped, kDrones * kSteps);

  const auto rep =
      test::RunCommand(test::BinDir() + "/swarmtrack report " + tag + ".mcap --json " + tag + "-report.json");
  ASSERT_EQ(rep.status, 0) << rep.output;
  const nlohmann::json recorded = report::ReadJsonFile(tag + "-report.json");
  const nlohmann::json launch = report::ReadJsonFile(tag + ".json");
  const nlohmann::json simulated = report::ReadJsonFile(dir_ + "/simulate.json");
  ASSERT_TRUE(launch.value("ok", false)) << launch.dump(2);
  EXPECT_EQ(recorded.value("recorded_by", ""), "launch");
  // Equal to simulate's report (launch flies simulate's flight exactly) ...
  EXPECT_EQ(Deterministic(recorded, false).dump(2), Deterministic(simulated, false).dump(2));
  // ... and to launch's own, solve times included (the same messages).
  for (const char* k : {"shots", "min_separation_m", "min_obstacle_clearance_m", "mpc_budget_cuts", "mpc_solves",
                        "mpc_failures", "mpc_solve_ms_median", "mpc_solve_ms_max", "mpc_solve_cpu_ms_median"}) {
    if (std::string(k) == "shots") {
      ASSERT_EQ(recorded[k].size(), launch[k].size());
      for (std::size_t i = 0; i < launch[k].size(); ++i) {
        for (const auto& [key, value] : launch[k][i].items()) EXPECT_EQ(recorded[k][i][key], value) << k << i << key;
      }
    } else {
      EXPECT_EQ(recorded[k], launch[k]) << k;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Vendors, VideographyLaunchRecording,
                         ::testing::Values(std::make_pair("fastdds", 227), std::make_pair("mixed", 228)),
                         [](const auto& p) { return std::string(p.param.first); });

}  // namespace
}  // namespace swarmtrack
