// protocol::IsValid of the videography messages: a good sample passes, and each kind of bad field
// (NaN, out of range, inconsistent counts, wrong sender) is rejected with the field named.

#include "swarmtrack/protocol/videography_packets.h"

#include <gtest/gtest.h>

#include <functional>

namespace swarmtrack::protocol {
namespace {

ShotAssignmentPacket GoodAssignment() {
  ShotAssignmentPacket p;
  p.header = {kPlannerSender, 1, 0};
  p.drones = 2;
  p.shots = 4;
  p.grid_dt_s = 0.5;
  p.grid_size = 181;
  p.objective = 3.0;
  p.entry_count = 2;
  for (std::uint8_t i = 0; i < 2; ++i) {
    auto& e = p.entries[i];
    e.drone = i;
    e.shot = i;
    e.start_s = 10.0 * i;
    e.end_s = 10.0 * i + 5.0;
    e.reference_first = 20U * i;
    e.reference_count = 12;
    for (std::size_t k = 0; k < 12; ++k) e.reference[k] = Vec3(1.0, 2.0, 3.0);
  }
  return p;
}

PredictedTrajectoryPacket GoodTrajectory() {
  PredictedTrajectoryPacket p;
  p.header = {1, 5, 100};
  p.step = 4;
  p.dt_s = 0.1;
  p.state = {1, 2, 3, 0.1, 0.2, 0.3};
  p.mpc_status = 0;
  p.point_count = 20;
  for (std::size_t k = 0; k < 20; ++k) p.points[k] = Vec3(1.0, 2.0, 3.0);
  return p;
}

FilmedTargetPacket GoodTarget() {
  FilmedTargetPacket p;
  p.header = {kWorldSender, 1, 0};
  p.position = Vec3(1.0, 2.0, 0.15);
  p.heading_rad = 0.5;
  p.speed_mps = 1.0;
  p.yaw_rate_rad_s = 0.1;
  return p;
}

TargetPredictionPacket GoodPrediction() {
  TargetPredictionPacket p;
  p.header = {1, 1, 0};
  p.position = Vec3(1.0, 2.0, 0.15);
  p.heading_rad = 0.5;
  p.speed_mps = 1.0;
  p.yaw_rate_rad_s = 0.1;
  p.point_count = 20;
  for (std::size_t k = 0; k < 20; ++k) {
    p.points[k] = Vec3(1.0 + 0.1 * static_cast<double>(k), 2.0, 0.15);
    p.headings[k] = 0.5 + 0.01 * static_cast<double>(k);
  }
  return p;
}

template <typename T>
void ExpectRejected(T p, const std::function<void(T&)>& spoil, const std::string& field) {
  spoil(p);
  std::string why;
  EXPECT_FALSE(IsValid(p, &why)) << field;
  EXPECT_NE(why.find(field), std::string::npos) << "'" << why << "' does not name " << field;
}

TEST(VideographyPackets, GoodSamplesPass) {
  std::string why;
  EXPECT_TRUE(IsValid(GoodAssignment(), &why)) << why;
  EXPECT_TRUE(IsValid(GoodTrajectory(), &why)) << why;
  EXPECT_TRUE(IsValid(GoodTarget(), &why)) << why;
}

TEST(VideographyPackets, BadAssignmentsAreRejectedWithTheField) {
  const auto a = GoodAssignment();
  ExpectRejected<ShotAssignmentPacket>(
      a, [](auto& p) { p.header.sender = 3; }, "sender");
  ExpectRejected<ShotAssignmentPacket>(
      a, [](auto& p) { p.drones = 0; }, "drones");
  ExpectRejected<ShotAssignmentPacket>(
      a, [](auto& p) { p.grid_dt_s = kNaN; }, "grid_dt_s");
  ExpectRejected<ShotAssignmentPacket>(
      a, [](auto& p) { p.entry_count = 33; }, "entry_count");
  ExpectRejected<ShotAssignmentPacket>(
      a, [](auto& p) { p.entries[1].drone = 2; }, "entries[1].drone");
  ExpectRejected<ShotAssignmentPacket>(
      a, [](auto& p) { p.entries[1].shot = 4; }, "entries[1].shot");
  ExpectRejected<ShotAssignmentPacket>(
      a, [](auto& p) { p.entries[0].end_s = 0.0; }, "entries[0].end_s");
  ExpectRejected<ShotAssignmentPacket>(
      a, [](auto& p) { p.entries[0].start_s = kNaN; }, "entries[0].start_s");
  ExpectRejected<ShotAssignmentPacket>(
      a, [](auto& p) { p.entries[1].reference_first = 175; }, "entries[1].reference");
  ExpectRejected<ShotAssignmentPacket>(
      a, [](auto& p) { p.entries[0].reference_count = 0; }, "entries[0].reference_count");
  ExpectRejected<ShotAssignmentPacket>(
      a, [](auto& p) { p.entries[0].reference[11].z() = kNaN; }, "entries[0].reference[11]");
  ExpectRejected<ShotAssignmentPacket>(
      a, [](auto& p) { p.status = 2; }, "status");
}

TEST(VideographyPackets, BadTrajectoriesAndTargetsAreRejectedWithTheField) {
  const auto t = GoodTrajectory();
  ExpectRejected<PredictedTrajectoryPacket>(
      t, [](auto& p) { p.header.sender = 16; }, "sender");
  ExpectRejected<PredictedTrajectoryPacket>(
      t, [](auto& p) { p.header.sequence = 0; }, "sequence");
  ExpectRejected<PredictedTrajectoryPacket>(
      t, [](auto& p) { p.dt_s = 0.0; }, "dt_s");
  ExpectRejected<PredictedTrajectoryPacket>(
      t, [](auto& p) { p.state[1] = kNaN; }, "state[0..2]");
  ExpectRejected<PredictedTrajectoryPacket>(
      t, [](auto& p) { p.state[3] = 1e4; }, "state[3]");
  ExpectRejected<PredictedTrajectoryPacket>(
      t, [](auto& p) { p.input[4] = kNaN; }, "input[4]");
  ExpectRejected<PredictedTrajectoryPacket>(
      t, [](auto& p) { p.mpc_status = 7; }, "mpc_status");
  ExpectRejected<PredictedTrajectoryPacket>(
      t, [](auto& p) { p.point_count = 65; }, "point_count");
  ExpectRejected<PredictedTrajectoryPacket>(
      t, [](auto& p) { p.points[19].x() = 2e6; }, "points[19]");
  ExpectRejected<PredictedTrajectoryPacket>(
      t, [](auto& p) { p.solve_ms = -1.0; }, "solve_ms");
  const auto g = GoodTarget();
  ExpectRejected<FilmedTargetPacket>(
      g, [](auto& p) { p.header.sender = 0; }, "sender");
  ExpectRejected<FilmedTargetPacket>(
      g, [](auto& p) { p.position.y() = kNaN; }, "position");
  ExpectRejected<FilmedTargetPacket>(
      g, [](auto& p) { p.speed_mps = -1.0; }, "speed_mps");
  ExpectRejected<FilmedTargetPacket>(
      g, [](auto& p) { p.sim_time_s = -1.0; }, "sim_time_s");
  ExpectRejected<FilmedTargetPacket>(
      g, [](auto& p) { p.yaw_rate_rad_s = kNaN; }, "yaw_rate_rad_s");
}

TEST(VideographyPackets, BadTargetPredictionsAreRejectedWithTheField) {
  const auto p0 = GoodPrediction();
  std::string why;
  EXPECT_TRUE(IsValid(p0, &why)) << why;
  auto stop = p0;
  stop.stop = true;
  stop.point_count = 0;
  stop.position = Vec3::Constant(kNaN);  // nothing but the header and time is read with stop
  EXPECT_TRUE(IsValid(stop, &why)) << why;
  ExpectRejected<TargetPredictionPacket>(
      p0, [](auto& p) { p.header.sender = kWorldSender; }, "sender");
  ExpectRejected<TargetPredictionPacket>(
      p0, [](auto& p) { p.header.sequence = 0; }, "sequence");
  ExpectRejected<TargetPredictionPacket>(
      p0, [](auto& p) { p.sim_time_s = -1.0; }, "sim_time_s");
  ExpectRejected<TargetPredictionPacket>(
      p0, [](auto& p) { p.position.x() = kNaN; }, "position");
  ExpectRejected<TargetPredictionPacket>(
      p0, [](auto& p) { p.heading_rad = kNaN; }, "heading_rad");
  ExpectRejected<TargetPredictionPacket>(
      p0, [](auto& p) { p.speed_mps = -0.5; }, "speed_mps");
  ExpectRejected<TargetPredictionPacket>(
      p0, [](auto& p) { p.yaw_rate_rad_s = 1e4; }, "yaw_rate_rad_s");
  ExpectRejected<TargetPredictionPacket>(
      p0, [](auto& p) { p.point_count = 0; }, "point_count");
  ExpectRejected<TargetPredictionPacket>(
      p0, [](auto& p) { p.point_count = 65; }, "point_count");
  ExpectRejected<TargetPredictionPacket>(
      p0, [](auto& p) { p.points[19].z() = kNaN; }, "points[19]");
  ExpectRejected<TargetPredictionPacket>(
      p0, [](auto& p) { p.headings[7] = kNaN; }, "headings[7]");
  ExpectRejected<TargetPredictionPacket>(
      stop, [](auto& p) { p.point_count = 3; }, "point_count");
}

}  // namespace
}  // namespace swarmtrack::protocol
