#include "swarmtrack/chameleon/gimbal.h"

#include <gtest/gtest.h>

#include "swarmtrack/core/random.h"

namespace swarmtrack::chameleon {
namespace {

TEST(Gimbal, KnownRotations) {
  // Yaw 90 deg: x_c' -> y_c'.
  const Mat3 r = GimbalRotation({kPi / 2, 0, 0});
  EXPECT_LT((r * Vec3::UnitX() - Vec3::UnitY()).norm(), 1e-15);
  // Pitch 30 deg alone tilts the optical axis z towards -y: [0, -sin, cos].
  const Mat3 p = GimbalRotation({0, 0, DegToRad(30)});
  EXPECT_LT((p * Vec3::UnitZ() - Vec3(0, -0.5, std::sqrt(3.0) / 2)).norm(), 1e-15);
  // Order: yaw first (outer), then roll, then pitch.
  const GimbalAngles a{0.3, -0.2, 0.5};
  EXPECT_LT((GimbalRotation(a) - RotZ(0.3) * RotY(-0.2) * RotX(0.5)).norm(), 1e-15);
}

TEST(Gimbal, DecomposeRoundTrip) {
  const std::uint64_t seed = 7;
  Rng rng(seed);
  for (int k = 0; k < 500; ++k) {
    const GimbalAngles a{rng.Uniform(-kPi, kPi), rng.Uniform(-1.5, 1.5), rng.Uniform(-kPi, kPi)};
    GimbalAngles b;
    ASSERT_EQ(DecomposeGimbal(GimbalRotation(a), &b), ErrorCode::kOk) << "seed " << seed;
    EXPECT_NEAR(b.yaw, a.yaw, 1e-9) << "seed " << seed << " k " << k;
    EXPECT_NEAR(b.roll, a.roll, 1e-9);
    EXPECT_NEAR(b.pitch, a.pitch, 1e-9);
  }
}

TEST(Gimbal, GimbalLockReportedNotThrown) {
  for (double roll : {kPi / 2, -kPi / 2}) {
    const Mat3 r = GimbalRotation({0.4, roll, 1.1});
    GimbalAngles b;
    EXPECT_EQ(DecomposeGimbal(r, &b), ErrorCode::kGimbalLock);
    EXPECT_NEAR(b.roll, roll, 1e-12);
    // The reported angles must still reproduce the matrix.
    EXPECT_LT((GimbalRotation(b) - r).norm(), 1e-9);
  }
  // Near but not at the singularity is fine.
  GimbalAngles b;
  EXPECT_EQ(DecomposeGimbal(GimbalRotation({0.4, kPi / 2 - 1e-3, 1.1}), &b), ErrorCode::kOk);
}

TEST(Gimbal, TrackingJointsCompensateBodyAttitude) {
  const std::uint64_t seed = 11;
  Rng rng(seed);
  for (int k = 0; k < 200; ++k) {
    const Mat3 body = RotZ(rng.Uniform(-kPi, kPi)) * RotY(rng.Uniform(-0.5, 0.5)) * RotX(rng.Uniform(-0.5, 0.5));
    const Mat3 desired = GimbalRotation({rng.Uniform(-kPi, kPi), 0.0, rng.Uniform(0, 1.4)});
    GimbalAngles j;
    ASSERT_EQ(TrackingGimbalJoints(body, desired, &j), ErrorCode::kOk) << "seed " << seed;
    EXPECT_LT((CameraFromJoints(body, j) - desired).norm(), 1e-9) << "seed " << seed << " k " << k;
  }
  // Level, zero-yaw body: joint angles equal the inertial ones.
  GimbalAngles j;
  const GimbalAngles a{0.2, 0.1, 0.6};
  ASSERT_EQ(TrackingGimbalJoints(Mat3::Identity(), GimbalRotation(a), &j), ErrorCode::kOk);
  EXPECT_NEAR(j.yaw, a.yaw, 1e-12);
  EXPECT_NEAR(j.roll, a.roll, 1e-12);
  EXPECT_NEAR(j.pitch, a.pitch, 1e-12);
  // A body yawed +30 deg about z_W puts the gimbal base at C' yaw -30 deg (z_c' points down),
  // so holding inertial yaw 0 takes joint yaw +30 deg.
  ASSERT_EQ(TrackingGimbalJoints(RotZ(DegToRad(30)), Mat3::Identity(), &j), ErrorCode::kOk);
  EXPECT_NEAR(j.yaw, DegToRad(30), 1e-12);
}

TEST(Gimbal, CentralCameraStaysZenithal) {
  const std::uint64_t seed = 13;
  Rng rng(seed);
  for (int k = 0; k < 200; ++k) {
    const double yaw = rng.Uniform(-kPi, kPi);
    const Mat3 body = RotZ(yaw) * RotY(rng.Uniform(-1.0, 1.0)) * RotX(rng.Uniform(-1.0, 1.0));
    CentralGimbalSolution s;
    ASSERT_EQ(CentralGimbalJoints(body, &s), ErrorCode::kOk) << "seed " << seed;
    const Mat3 c = CameraFromJoints(body, {0.0, s.roll, s.pitch});
    EXPECT_LT((c * Vec3::UnitZ() - Vec3::UnitZ()).norm(), 1e-12) << "seed " << seed << " k " << k;
    EXPECT_LT((c - RotZ(s.camera_yaw)).norm(), 1e-12);
  }
  // Level body: no joint motion and the camera yaw is -psi_b (§3.4.1).
  CentralGimbalSolution s;
  ASSERT_EQ(CentralGimbalJoints(RotZ(0.8), &s), ErrorCode::kOk);
  EXPECT_NEAR(s.roll, 0, 1e-12);
  EXPECT_NEAR(s.pitch, 0, 1e-12);
  EXPECT_NEAR(s.camera_yaw, -0.8, 1e-12);
  // Tilted by 90 deg about the body y axis then the x axis: the vertical is out of reach uniquely.
  EXPECT_EQ(CentralGimbalJoints(RotX(kPi / 2) * RotY(kPi / 2), &s), ErrorCode::kGimbalLock);
}

}  // namespace
}  // namespace swarmtrack::chameleon
