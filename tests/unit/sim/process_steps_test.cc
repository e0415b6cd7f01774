// The per-process step classes that sim::Simulation and the services share.

#include "swarmtrack/sim/process_steps.h"

#include <gtest/gtest.h>

#include "swarmtrack/sim/simulation.h"

namespace swarmtrack::sim {
namespace {

constexpr std::uint64_t kSeed = 20261216;

scenario::Scenario FiveVehicles() {
  scenario::Scenario s;
  s.vehicles = 5;
  s.seed = kSeed;
  return s;
}

estimation::TargetEstimate Tracking(const Vec2& p) {
  estimation::TargetEstimate e;
  e.valid = true;
  e.stage = protocol::FlightMode::kTrack;
  e.position = p;
  e.velocity = Vec2(0.5, -0.25);
  return e;
}

TEST(SensingProcess, BroadcastCarriesThePreviousEstimateOnlyWhenValid) {
  const auto s = FiveVehicles();
  SensingProcess sensing(s, kSeed, 2);
  const control::MultirotorState plant{Vec3(10.0, -4.0, 30.0), Vec3(1.0, 2.0, 0.0), 0.3};
  const auto none = sensing.Step(0, 0, plant, Vec2(0.0, 0.0), estimation::TargetEstimate{});
  EXPECT_FALSE(none.state.has_centre);
  EXPECT_EQ(none.state.mode, protocol::FlightMode::kPatrol);
  const auto some = sensing.Step(1, 50'000'000, plant, Vec2(0.0, 0.0), Tracking(Vec2(3.0, 4.0)));
  EXPECT_TRUE(some.state.has_centre);
  EXPECT_EQ(some.state.mode, protocol::FlightMode::kTrack);
  EXPECT_EQ(some.state.orbit_centre, Vec2(3.0, 4.0));
  EXPECT_EQ(some.state.velocity, plant.velocity) << "the broadcast carries the true velocity (seed " << kSeed << ")";
}

TEST(SensingProcess, PacketsCarryTheReadingStepStampAndRisingSequences) {
  const auto s = FiveVehicles();
  SensingProcess sensing(s, kSeed, 1);
  const control::MultirotorState plant{Vec3(20.0, 0.0, 30.0), Vec3::Zero(), kPi};  // looking at the origin
  for (std::uint64_t k = 0; k < 3; ++k) {
    const auto stamp = static_cast<std::int64_t>(k) * 50'000'000;
    const auto out = sensing.Step(k, stamp, plant, Vec2(0.0, 0.0), estimation::TargetEstimate{});
    SCOPED_TRACE("step " + std::to_string(k) + " seed " + std::to_string(kSeed));
    EXPECT_EQ(out.observation.header.sender, 1U);
    EXPECT_EQ(out.state.header.sender, 1U);
    EXPECT_EQ(out.observation.header.sequence, k + 1);
    EXPECT_EQ(out.state.header.sequence, k + 1);
    EXPECT_EQ(out.observation.header.stamp_ns, stamp);
    EXPECT_EQ(out.state.header.stamp_ns, stamp);
    EXPECT_EQ(out.observation.step, k);
    EXPECT_EQ(out.state.step, k);
    EXPECT_TRUE(out.reading.target_visible);
    EXPECT_EQ(out.observation.target_visible, out.reading.target_visible);
    EXPECT_EQ(out.observation.bearing_rad, out.reading.bearing_rad);
    EXPECT_EQ(out.observation.yaw_rad, out.reading.yaw_rad);
    EXPECT_EQ(out.observation.gps_position, out.reading.gps_position);
    EXPECT_EQ(out.state.position, out.reading.gps_position);
    EXPECT_EQ(out.state.yaw_rad, out.reading.yaw_rad);
  }
}

TEST(SensingProcess, NoiseIsTheVehiclesOwnStreamInEveryProcess) {
  const auto s = FiveVehicles();
  SensingProcess a(s, kSeed, 3);
  SensingProcess b(s, kSeed, 3);
  SensingProcess other(s, kSeed, 4);
  const control::MultirotorState plant{Vec3(20.0, 0.0, 30.0), Vec3::Zero(), kPi};
  const auto ra = a.Step(0, 0, plant, Vec2::Zero(), {}).reading;
  const auto rb = b.Step(0, 0, plant, Vec2::Zero(), {}).reading;
  const auto ro = other.Step(0, 0, plant, Vec2::Zero(), {}).reading;
  EXPECT_EQ(ra.gps_position, rb.gps_position) << "seed " << kSeed;
  EXPECT_EQ(ra.bearing_rad, rb.bearing_rad) << "seed " << kSeed;
  EXPECT_NE(ra.gps_position, ro.gps_position) << "vehicles 3 and 4 drew the same GPS noise, seed " << kSeed;
}

TEST(ControlProcess, HearsNeighboursButNotItself) {
  const auto s = FiveVehicles();
  ControlProcess control(s, kSeed, 0, s.radio.range_m, 20);
  protocol::VehicleStatePacket own;
  own.header.sender = 0;
  own.position = Vec3(0.0, 0.0, 30.0);
  protocol::VehicleStatePacket near = own;
  near.header.sender = 1;
  near.position = Vec3(5.0, 0.0, 30.0);
  control.Hear(own, 0);
  control.Hear(near, 0);
  const auto heard = control.neighbours().Current(own.position, 0);
  ASSERT_EQ(heard.size(), 1U);
  EXPECT_EQ(heard[0]->header.sender, 1U);
  EXPECT_TRUE(control.neighbours().Current(own.position, 21).empty()) << "a neighbour outlived its timeout";
}

TEST(ControlProcess, SetpointIsTheControllersForTheSameInputs) {
  const auto s = FiveVehicles();
  ControlProcess control(s, kSeed, 0, s.radio.range_m, 20);
  control::VehicleController reference(0, kSeed, s.orbit, s.patrol);
  protocol::VehicleStatePacket near;
  near.header.sender = 1;
  near.position = Vec3(5.0, 0.0, 30.0);
  control.Hear(near, 0);
  const Vec3 gps(0.0, 0.0, 30.0);
  const auto estimate = Tracking(Vec2(20.0, 5.0));
  control::GuidanceInput in;
  in.position = gps.head<2>();
  in.has_estimate = true;
  in.centre = estimate.position;
  in.centre_velocity = estimate.velocity;
  const std::vector<control::Neighbour> neighbours{{1, Vec2(5.0, 0.0)}};
  const auto want = reference.Compute(in, neighbours, s.dt_s);
  const auto got = control.Compute(0, gps, estimate, s.dt_s);
  EXPECT_EQ(got.position, want.position) << "seed " << kSeed;
  EXPECT_EQ(got.velocity, want.velocity);
  EXPECT_EQ(got.look_at, want.look_at);
  // Without the neighbour the phase spacing has nobody to space from: a different setpoint.
  ControlProcess alone(s, kSeed, 0, s.radio.range_m, 20);
  const auto lonely = alone.Compute(0, gps, estimate, s.dt_s);
  EXPECT_NE(lonely.position, got.position) << "the neighbour heard did not reach the controller";
}

TEST(WorldProcess, StartsFromThePlacementAndAdvancesTheTargetByItsModel) {
  auto s = FiveVehicles();
  s.target.kind = target::MotionKind::kSinger;  // random: the world must draw from the run's target stream
  WorldProcess world(s, kSeed);
  const auto placement = InitialPlacement(s, kSeed);
  ASSERT_EQ(world.plants().size(), placement.size());
  for (std::size_t i = 0; i < placement.size(); ++i) EXPECT_EQ(world.plants()[i].position, placement[i].position);
  target::TargetState expected = target::Initial(s.target);
  Rng rng = Rng::Stream(kSeed, StreamPurpose::kTargetMotion);
  for (int k = 0; k < 40; ++k) {
    world.Advance();
    expected = target::Advance(s.target, expected, s.dt_s, rng);
  }
  EXPECT_EQ(world.target().position, expected.position) << "seed " << kSeed;
  EXPECT_NE(world.target().position, target::Initial(s.target).position) << "the target did not move";
}

TEST(WorldProcess, UncommandedVehicleHoldsAndCommandedOneFlies) {
  const auto s = FiveVehicles();
  WorldProcess world(s, kSeed);
  const Vec3 start0 = world.plants()[0].position;
  const Vec3 start1 = world.plants()[1].position;
  control::Setpoint go;
  go.position = start1 + Vec3(10.0, 0.0, 0.0);
  go.look_at = go.position.head<2>();
  world.Command(1, go);
  for (int k = 0; k < 60; ++k) world.Advance();
  EXPECT_LT((world.plants()[0].position - start0).norm(), 1e-6) << "vehicle 0 was never commanded and moved";
  EXPECT_LT((world.plants()[1].position - go.position).norm(), (start1 - go.position).norm() / 2)
      << "vehicle 1 did not fly towards its setpoint";
}

TEST(WorldProcessDeathTest, CommandToAVehicleThatDoesNotExistIsAProgrammerError) {
  const auto s = FiveVehicles();
  WorldProcess world(s, kSeed);
  EXPECT_DEATH(world.Command(5, control::Setpoint{}), "no such vehicle");
}

}  // namespace
}  // namespace swarmtrack::sim
