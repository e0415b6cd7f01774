// Target motion, sensing, plant and orbit geometry against analytic references.

#include <gtest/gtest.h>

#include <cmath>

#include "swarmtrack/control/multirotor.h"
#include "swarmtrack/control/orbit_controller.h"
#include "swarmtrack/protocol/packets.h"
#include "swarmtrack/sensing/bearing_camera.h"
#include "swarmtrack/target/target_motion.h"

namespace swarmtrack {
namespace {

TEST(TargetMotion, FigureEightIsPeriodicWithEightMetresPerSecondPeak) {
  target::MotionParams p;
  p.kind = target::MotionKind::kFigureEight;
  Rng rng(1);
  const double period = 1.0 / p.eight_frequency_hz;
  auto s = target::Initial(p);
  double peak = 0.0;
  const int steps = static_cast<int>(std::round(period / 0.01));
  for (int k = 0; k < steps; ++k) {
    s = target::Advance(p, s, period / steps, rng);
    peak = std::max(peak, s.velocity.norm());
  }
  EXPECT_LT(s.position.norm(), 1e-9);
  // At the crossing both axes peak: 2 pi d omega sqrt(2^2 + 1) = 8.01 m/s ("based on the maximum
  // velocity of the agents").
  EXPECT_NEAR(peak, 2.0 * kPi * 20.0 * 0.0285 * std::sqrt(5.0), 0.01);
  // Velocity is the derivative of position.
  auto a = target::Advance(p, target::Initial(p), 1.0, rng);
  auto b = target::Advance(p, target::Initial(p), 1.0 + 1e-6, rng);
  EXPECT_LT(((b.position - a.position) / 1e-6 - a.velocity).norm(), 1e-4);
}

TEST(TargetMotion, SingerStaysBelowItsSpeedCap) {
  target::MotionParams p;
  p.kind = target::MotionKind::kSinger;
  Rng rng(4);
  auto s = target::Initial(p);
  for (int k = 0; k < 600; ++k) {
    s = target::Advance(p, s, 1.0, rng);
    ASSERT_LE(s.velocity.norm(), p.singer_max_speed_mps + 1e-9) << "step " << k << " seed 4";
  }
  EXPECT_GT(s.position.norm(), 1.0);
}

TEST(TargetMotion, ConstantVelocityReadsSpeedAlongHeading) {
  target::MotionParams p;
  p.kind = target::MotionKind::kConstantVelocity;
  p.speed_mps = 8.0;
  Rng rng(1);
  const auto s = target::Advance(p, target::Initial(p), 10.0, rng);
  EXPECT_NEAR(s.position.norm(), 80.0, 1e-9);
  EXPECT_NEAR(s.position.x(), s.position.y(), 1e-9);
}

TEST(Sensing, BearingIsCounterClockwisePositiveAndFovLimited) {
  sensing::CameraParams cam;
  // Vehicle at origin looking along +x; target at 45 deg left (CCW).
  EXPECT_NEAR(sensing::TrueBearing(Vec3::Zero(), 0.0, Vec2(10, 10)), kPi / 4.0, 1e-12);
  EXPECT_FALSE(sensing::InFieldOfView(cam, Vec3::Zero(), 0.0, Vec2(10, 10)));  // 45 > 30 deg
  EXPECT_TRUE(sensing::InFieldOfView(cam, Vec3::Zero(), 0.0, Vec2(20, 5)));
  EXPECT_FALSE(sensing::InFieldOfView(cam, Vec3::Zero(), 0.0, Vec2(31, 0)));  // beyond R_max
}

TEST(Sensing, NoiseHasTheConfiguredSpreadAndStreamsStayAligned) {
  sensing::CameraParams cam;
  sensing::NavigationParams nav;
  auto noise = sensing::SensorNoiseStreams::ForVehicle(9, 2);
  double sq = 0.0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    // Alternate visible/invisible: the streams must advance the same either way.
    const Vec2 target = k % 2 == 0 ? Vec2(10, 0) : Vec2(-10, 0);
    const auto r = sensing::Sense(cam, nav, Vec3::Zero(), 0.0, target, noise);
    if (r.target_visible) sq += r.bearing_rad * r.bearing_rad;
  }
  EXPECT_NEAR(std::sqrt(sq / (n / 2)), cam.bearing_sigma_rad, 0.05 * cam.bearing_sigma_rad);
}

TEST(Multirotor, RespectsSpeedAndAccelerationLimits) {
  control::MultirotorParams p;
  control::MultirotorState s;
  control::Setpoint far;
  far.position = Vec3(1000, 0, 10);
  far.look_at = Vec2(2000, 0);
  Vec3 v_prev = s.velocity;
  for (int k = 0; k < 200; ++k) {
    s = control::StepMultirotor(p, s, far, 0.05);
    ASSERT_LE(s.velocity.norm(), p.max_speed_mps + 1e-9);
    ASSERT_LE((s.velocity - v_prev).norm() / 0.05, p.max_accel_mps2 + 1e-6);
    v_prev = s.velocity;
  }
  EXPECT_NEAR(s.velocity.norm(), p.max_speed_mps, 1e-6);
  EXPECT_NEAR(s.camera_yaw_rad, 0.0, 1e-9);
}

TEST(Orbit, SpacingConvergesToEqualGaps) {
  control::OrbitParams p;
  p.radius_m = 15.0;
  std::vector<double> phase{0.0, 0.2, 0.5};
  for (int k = 0; k < 4000; ++k) {
    std::vector<double> next = phase;
    for (std::size_t i = 0; i < phase.size(); ++i) {
      std::vector<control::Neighbour> nb;
      for (std::size_t j = 0; j < phase.size(); ++j) {
        if (j != i) nb.push_back({static_cast<VehicleId>(j), 15.0 * Vec2(std::cos(phase[j]), std::sin(phase[j]))});
      }
      const Vec2 pos = 15.0 * Vec2(std::cos(phase[i]), std::sin(phase[i]));
      next[i] = phase[i] + 0.05 * control::SpacedAngularRate(p, Vec2::Zero(), pos, nb);
    }
    phase = next;
  }
  for (std::size_t i = 0; i < phase.size(); ++i) {
    const double gap = std::remainder(phase[(i + 1) % 3] - phase[i], 2.0 * kPi);
    EXPECT_NEAR(std::abs(gap), 2.0 * kPi / 3.0, 0.01);
  }
}

TEST(Protocol, RejectsNanOutOfRangeAndBadSizes) {
  protocol::ConsensusPacket p;
  p.header.sender = 1;
  p.header.sequence = 1;
  p.sender_position = Vec3(0, 0, 10);
  p.mass_size = 6;
  std::string why;
  EXPECT_TRUE(protocol::IsValid(p, &why)) << why;
  p.mass[2] = kNaN;
  EXPECT_FALSE(protocol::IsValid(p, &why));
  EXPECT_NE(why.find("mass[2]"), std::string::npos);
  p.mass[2] = 0.0;
  p.mass_size = 40;
  EXPECT_FALSE(protocol::IsValid(p, &why));
  p.mass_size = 6;
  p.sender_position.x() = 1e9;
  EXPECT_FALSE(protocol::IsValid(p, &why));
  p.sender_position.x() = 0;
  p.send_mono_ns = -1;  // a send stamp is a clock reading or 0 (unknown)
  EXPECT_FALSE(protocol::IsValid(p, &why));
  EXPECT_NE(why.find("send_mono_ns"), std::string::npos);
  p.send_mono_ns = 0;
  EXPECT_TRUE(protocol::IsValid(p, &why)) << why;
  p.header.sequence = 0;
  EXPECT_FALSE(protocol::IsValid(p, &why));
}

TEST(Protocol, TargetEstimateNamesAnUnknownTargetId) {
  protocol::TargetEstimatePacket e;
  e.header.sender = 2;
  e.header.sequence = 1;
  e.target = protocol::kMaxTargets - 1;
  e.valid = true;
  e.stage = protocol::FlightMode::kTrack;
  e.position = Vec2(1.0, 2.0);
  e.velocity = Vec2(0.5, 0.0);
  e.covariance = Eigen::Matrix4d::Identity();
  std::string why;
  EXPECT_TRUE(protocol::IsValid(e, &why)) << why;
  e.target = protocol::kMaxTargets;
  EXPECT_FALSE(protocol::IsValid(e, &why));
  EXPECT_NE(why.find("target id 64"), std::string::npos) << why;
}

}  // namespace
}  // namespace swarmtrack
