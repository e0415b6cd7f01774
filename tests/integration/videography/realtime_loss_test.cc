// In real time, a drone whose peer's prediction is late or lost still keeps its clearance (§IV's
// asynchronous scheme: each drone avoids the others with the predictions it last received, shifted
// by their age). `swarmtrack launch --realtime --loss 0.4` flies converging-shots.toml, where both
// drones fly from opposite sides of the car to the same viewpoint, with 40 % of the peers'
// predictions dropped by the radio loss emulation. Asserted: the drones stay apart by the safety
// radius, the loss was applied (lost predictions counted, about 40 % of those received) and the
// drones stepped on older ones (late predictions counted).
// Negative control (in process, cheap): with the collision slack off (safety radius 0 in the MPC)
// the same flight brings the drones together, so the scenario does test the slack.
// Domain 224. Manual run in a namespace: ip netns exec NS ctest -R videography_realtime_loss.

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "swarmtrack/test_support/support.h"

namespace {

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

nlohmann::json Load(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
}

// The MPC's safety radius in the scenario (mpc.safety_radius_m).
constexpr double kSafetyRadius = 1.0;
// The clearance is the MPC's collision slack, a hinge with a large weight (a soft constraint, as
// in §IV): it gives a few millimetres (measured 0.996 m in process, 0.998 m in real time with
// 40 % loss), so the assertion allows 5 % of the radius; without the slack the drones meet (0.0 m).
constexpr double kTolerance = 0.05 * kSafetyRadius;

class VideographyRealtimeLoss : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = swarmtrack::test::MakeTempDir("videography-realtime-loss");
    scenario_ = swarmtrack::test::SourceDir() + "/tests/integration/videography/converging-shots.toml";
  }
  std::string dir_, scenario_;
};

TEST_F(VideographyRealtimeLoss, WithoutTheCollisionSlackTheDronesMeet) {
  const std::string bin = swarmtrack::test::BinDir();
  const std::string cmd = bin + "/swarmtrack simulate " + scenario_ +
                          " --duration 15 --set mpc.safety_radius_m=0 --quiet --json " + dir_ + "/off.json > " + dir_ +
                          "/off.log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd << "\n" << Slurp(dir_ + "/off.log");
  const nlohmann::json j = Load(dir_ + "/off.json");
  ASSERT_TRUE(j.is_object()) << Slurp(dir_ + "/off.json");
  EXPECT_LT(j.at("min_separation_m").get<double>(), 0.5 * kSafetyRadius)
      << "the scenario must bring the drones together when nothing keeps them apart";
}

TEST_F(VideographyRealtimeLoss, DronesKeepTheirClearanceWithFortyPercentOfPredictionsLost) {
  const std::string bin = swarmtrack::test::BinDir();
  const std::string tag = dir_ + "/realtime";
  // The paper's 40 ms iterate cut: in real time the budget is the wall clock.
  const std::string cmd = bin + "/swarmtrack launch " + scenario_ +
                          " --realtime --loss 0.4 --duration 15 --set mpc.max_wall_s=0.04 --domain 224 --run-dir " +
                          tag + "-run --json " + tag + ".json > " + tag + ".log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd << "\n" << Slurp(tag + ".log");
  const nlohmann::json j = Load(tag + ".json");
  ASSERT_TRUE(j.is_object()) << Slurp(tag + ".log");
  ASSERT_TRUE(j.at("ok").get<bool>()) << j.dump(2);
  EXPECT_EQ(j.at("mode").get<std::string>(), "launch-realtime");
  EXPECT_EQ(j.at("steps").get<int>(), 150);
  EXPECT_GE(j.at("min_separation_m").get<double>(), kSafetyRadius - kTolerance) << j.dump(2);
  EXPECT_GE(j.at("min_obstacle_clearance_m").get<double>(), 0.45) << "obstacle margin 0.5 m";
  EXPECT_EQ(j.at("mpc_failures").get<int>(), 0);
  // The loss was applied: about 40 % of what arrived was dropped, and each drop left a drone
  // stepping on an older prediction.
  const auto lost = j.at("lost_peer_predictions").get<std::uint64_t>();
  const auto late = j.at("late_peer_predictions").get<std::uint64_t>();
  std::uint64_t received = 0;
  for (const auto& p : j.at("processes")) {
    if (p.at("summary").is_object()) received += p.at("summary").value("peer_predictions_received", std::uint64_t{0});
  }
  ASSERT_GT(received, 250u) << "both drones hear each other's predictions (149 each)";
  EXPECT_GT(lost, 0u);
  EXPECT_GT(late, 0u);
  const double fraction = static_cast<double>(lost) / static_cast<double>(received);
  EXPECT_GT(fraction, 0.25) << lost << " of " << received;
  EXPECT_LT(fraction, 0.55) << lost << " of " << received;
  EXPECT_GE(late, lost / 2) << "most lost predictions are needed by a step";
}

}  // namespace
