// The per-vehicle estimator's workflow: packets per step, rendezvous case 1 (a vehicle that sees
// nothing adopts the team's estimate through consensus), forgetting, and the static fixed point.

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <span>
#include <vector>

#include "swarmtrack/estimation/vehicle_estimator.h"

namespace swarmtrack::estimation {
namespace {

sensing::SensorReading Seeing(const Vec2& vehicle, const Vec2& target, const Vec2& look_at) {
  sensing::SensorReading r;
  r.gps_position << vehicle, 10.0;
  const Vec2 axis = look_at - vehicle;
  r.yaw_rad = std::atan2(axis.y(), axis.x());
  const Vec2 los = target - vehicle;
  r.bearing_rad = WrapPi(std::atan2(los.y(), los.x()) - r.yaw_rad);
  r.target_visible = std::abs(r.bearing_rad) < DegToRad(30.0);
  return r;
}

sensing::SensorReading Blind(const Vec2& vehicle) {
  sensing::SensorReading r;
  r.gps_position << vehicle, 10.0;
  r.yaw_rad = 0.0;
  return r;
}

// Runs one step for all estimators on a complete graph.
void Step(std::vector<VehicleEstimator>& team, std::uint64_t k, const std::vector<sensing::SensorReading>& readings) {
  const auto n = team.size();
  std::vector<protocol::ConsensusPacket> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = team[i].BeginStep(k, readings[i], static_cast<std::uint16_t>(n - 1));
  for (int r = 0; r < team[0].rounds_per_step(); ++r) {
    std::vector<protocol::ConsensusPacket> next(n);
    for (std::size_t i = 0; i < n; ++i) {
      std::vector<protocol::ConsensusPacket> inbox;
      for (std::size_t j = 0; j < n; ++j) {
        if (j != i) inbox.push_back(out[j]);
      }
      auto p = team[i].Advance(inbox);
      if (p) next[i] = *p;
    }
    out = next;
  }
  for (auto& e : team) ASSERT_TRUE(e.step_complete());
}

EstimatorParams Params(EstimatorKind kind) {
  EstimatorParams p;
  p.kind = kind;
  p.dt_s = 0.1;
  p.orbit_radius_m = 15.0;
  p.forget_after_steps = 30;
  return p;
}

// Packets a lone vehicle broadcasts in one step, and the exchange of each.
std::vector<protocol::Exchange> PacketsOfOneStep(VehicleEstimator& e, std::uint64_t k) {
  std::vector<protocol::Exchange> sent;
  std::optional<protocol::ConsensusPacket> p = e.BeginStep(k, Blind(Vec2(0, 0)), 0);
  while (p) {
    sent.push_back(p->exchange);
    EXPECT_FALSE(e.step_complete()) << "complete with a packet still to send";
    if (sent.size() > 100) break;
    p = e.Advance(std::span<const protocol::ConsensusPacket>{});
  }
  EXPECT_TRUE(e.step_complete());
  return sent;
}

TEST(VehicleEstimator, ThreePacketsPerStepDynamicAndWlsRoundsStatic) {
  using protocol::Exchange;
  // Tracking (paper: "each UAV sends 3 messages per time step"): WLS on the measures, the DKF
  // exchange, WLS on the estimates, one round each by default.
  VehicleEstimator d(0, Params(EstimatorKind::kDynamic));
  d.SetInitialCentre(Vec2(0, 0));
  const std::vector<Exchange> three{Exchange::kMeasurementWls, Exchange::kFilter, Exchange::kEstimateWls};
  EXPECT_EQ(PacketsOfOneStep(d, 0), three);
  EXPECT_EQ(d.rounds_per_step(), 3) << "the simulator runs rounds_per_step() rounds";
  // More rounds per exchange: that many packets of each exchange, in order.
  EstimatorParams p2 = Params(EstimatorKind::kDynamic);
  p2.rounds_per_exchange = 2;
  VehicleEstimator d2(0, p2);
  d2.SetInitialCentre(Vec2(0, 0));
  const std::vector<Exchange> six{Exchange::kMeasurementWls, Exchange::kMeasurementWls, Exchange::kFilter,
                                  Exchange::kFilter,         Exchange::kEstimateWls,    Exchange::kEstimateWls};
  EXPECT_EQ(PacketsOfOneStep(d2, 0), six);
  EXPECT_EQ(d2.rounds_per_step(), 6);
  // Static: wls_rounds rounds of WLS on the measures.
  EstimatorParams ps = Params(EstimatorKind::kStatic);
  ps.wls_rounds = 5;
  VehicleEstimator s(0, ps);
  s.SetInitialCentre(Vec2(0, 0));
  EXPECT_EQ(PacketsOfOneStep(s, 0), std::vector<Exchange>(5, Exchange::kMeasurementWls));
  EXPECT_EQ(s.rounds_per_step(), 5);
}

TEST(VehicleEstimator, BlindVehicleAdoptsTheTeamsEstimateAndForgetsItLater) {
  for (EstimatorKind kind : {EstimatorKind::kStatic, EstimatorKind::kDynamic}) {
    std::vector<VehicleEstimator> team;
    for (VehicleId id = 0; id < 3; ++id) team.emplace_back(id, Params(kind));
    const Vec2 target(3.0, -2.0);
    team[0].SetInitialCentre(Vec2(0.0, 0.0));
    team[1].SetInitialCentre(Vec2(0.0, 0.0));
    const Vec2 far(60.0, 60.0);
    for (std::uint64_t k = 0; k < 60; ++k) {
      // Two vehicles 90 degrees apart on their orbits see the target; the third sees nothing.
      std::vector<sensing::SensorReading> readings;
      for (int i = 0; i < 2; ++i) {
        const Vec2 centre = team[static_cast<std::size_t>(i)].estimate().position;
        const double phase = kPi + i * kPi / 2.0 + 0.05 * static_cast<double>(k);
        readings.push_back(Seeing(centre + 15.0 * Vec2(std::cos(phase), std::sin(phase)), target, centre));
      }
      readings.push_back(Blind(far));
      Step(team, k, readings);
    }
    ASSERT_TRUE(team[2].estimate().valid) << ToString(kind);
    EXPECT_LT((team[0].estimate().position - target).norm(), 0.1) << ToString(kind);
    EXPECT_LT((team[2].estimate().position - team[0].estimate().position).norm(), 0.1) << ToString(kind);
    // Nobody sees the target any more: after forget_after_steps (+ coasting) both patrol again.
    for (std::uint64_t k = 60; k < 60 + 80; ++k) Step(team, k, {Blind(Vec2(0, 30)), Blind(Vec2(0, -30)), Blind(far)});
    for (const auto& e : team) EXPECT_FALSE(e.estimate().valid) << ToString(kind) << " vehicle " << e.id();
  }
}

TEST(VehicleEstimator, CentreOnTheLineOfSightIsAFixedPoint) {
  std::vector<VehicleEstimator> team;
  team.emplace_back(0, Params(EstimatorKind::kStatic));
  const Vec2 target(5.0, 0.0);
  team[0].SetInitialCentre(Vec2(0.0, 0.0));
  // Vehicle on the x axis looking at the centre: the target lies on the line of sight.
  Step(team, 0, {Seeing(Vec2(-15.0, 0.0), target, Vec2(0.0, 0.0))});
  EXPECT_LT(team[0].estimate().position.norm(), 1e-9);
  EXPECT_TRUE(team[0].diagnostics().measured);
}

}  // namespace
}  // namespace swarmtrack::estimation
