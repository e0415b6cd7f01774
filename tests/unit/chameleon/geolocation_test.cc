#include "swarmtrack/chameleon/geolocation.h"

#include <gtest/gtest.h>

#include "swarmtrack/core/random.h"

namespace swarmtrack::chameleon {
namespace {

// Pixel of world point t seen by a camera at c with inertial orientation ^{c'}R_c.
Eigen::Vector2d PixelOf(const CameraIntrinsics& cam, const Vec3& c, const Mat3& c_prime_r_c, const Vec3& t) {
  const Vec3 p_c = (WorldFromPrimed() * c_prime_r_c).transpose() * (t - c);
  Eigen::Vector2d uv;
  EXPECT_EQ(Project(cam, p_c, &uv), ErrorCode::kOk);
  return uv;
}

TEST(Geolocation, CentralCameraKnownPoint) {
  CameraIntrinsics wide = CameraIntrinsics::WithFocal(2.8e-3);
  const Vec3 cam(10, 20, 50);
  const Vec3 target(30, -5, 0);
  for (double yaw : {0.0, 0.7, -2.0}) {
    const Eigen::Vector2d uv = PixelOf(wide, cam, RotZ(yaw), target);
    Vec3 out;
    ASSERT_EQ(GeolocateCentral(wide, uv, cam, yaw, &out), ErrorCode::kOk);
    EXPECT_LT((out - target).norm(), 1e-9) << "yaw " << yaw;
  }
  // Hand-derived: yaw 0, a target 5 m east of the nadir at 50 m altitude lies at
  // x_c = +5 (C' x = east), y_c = 0, so u = u0 + f_w * 5 / 50.
  Vec3 out;
  const Eigen::Vector2d uv(wide.u0_pix + wide.FocalWidthPix() * 0.1, wide.v0_pix);
  ASSERT_EQ(GeolocateCentral(wide, uv, cam, 0.0, &out), ErrorCode::kOk);
  EXPECT_LT((out - Vec3(15, 20, 0)).norm(), 1e-9);
  // Below ground: no intersection.
  EXPECT_EQ(GeolocateCentral(wide, uv, Vec3(0, 0, -1), 0.0, &out), ErrorCode::kNoGroundIntersection);
}

TEST(Geolocation, TrackingCameraRandomGeometry) {
  const std::uint64_t seed = 99;
  Rng rng(seed);
  CameraIntrinsics cam;
  for (int k = 0; k < 300; ++k) {
    const Vec3 c(rng.Uniform(-100, 100), rng.Uniform(-100, 100), rng.Uniform(10, 150));
    const Vec3 t(c.x() + rng.Uniform(-80, 80), c.y() + rng.Uniform(-80, 80), 0.0);
    // Aim roughly at the target, then perturb so the target is off-centre in the image.
    GimbalAngles aim;
    ASSERT_EQ(AimAtDirection(WorldFromPrimed().transpose() * (t - c), &aim), ErrorCode::kOk);
    aim.yaw += rng.Uniform(-0.01, 0.01);
    aim.pitch += rng.Uniform(-0.01, 0.01);
    aim.roll += rng.Uniform(-0.01, 0.01);
    const Mat3 r = GimbalRotation(aim);
    const Eigen::Vector2d uv = PixelOf(cam, c, r, t);
    Vec3 out;
    ASSERT_EQ(GeolocateTracking(cam, uv, c, r, &out), ErrorCode::kOk) << "seed " << seed;
    EXPECT_LT((out - t).norm(), 1e-8 * (t - c).norm()) << "seed " << seed << " k " << k;
  }
}

TEST(Geolocation, TrackingRayAboveHorizonFails) {
  CameraIntrinsics cam;
  Vec3 out;
  // Pitch 100 deg: the optical axis points above the horizon.
  EXPECT_EQ(GeolocateTracking(cam, Eigen::Vector2d(cam.u0_pix, cam.v0_pix), Vec3(0, 0, 50),
                              GimbalRotation({0, 0, DegToRad(100)}), &out),
            ErrorCode::kNoGroundIntersection);
}

TEST(Aiming, RecoversKnownDirection) {
  // Target 30 m east, 40 m north of the nadir, 50 m below. In C': x = 30, y = -40, z = 50.
  const Vec3 m(30, -40, 50);
  GimbalAngles a;
  ASSERT_EQ(AimAtDirection(m, &a), ErrorCode::kOk);
  EXPECT_DOUBLE_EQ(a.roll, 0.0);
  EXPECT_NEAR(a.pitch, std::atan2(50.0, 50.0), 1e-12);  // horizontal 50 m, vertical 50 m: 45 deg
  EXPECT_NEAR(a.yaw, std::atan2(30.0, 40.0), 1e-12);   // eq. (8): atan(m_x / -m_y)
  EXPECT_LT((GimbalRotation(a) * Vec3::UnitZ() - m.normalized()).norm(), 1e-12);
  // Straight down keeps the fallback yaw.
  ASSERT_EQ(AimAtDirection(Vec3(0, 0, 3), &a, 0.25), ErrorCode::kOk);
  EXPECT_DOUBLE_EQ(a.yaw, 0.25);
  EXPECT_DOUBLE_EQ(a.pitch, 0.0);
  EXPECT_EQ(AimAtDirection(Vec3(1, 0, -1), &a), ErrorCode::kNoGroundIntersection);
}

TEST(Aiming, FromImageCentresTarget) {
  const std::uint64_t seed = 5;
  Rng rng(seed);
  CameraIntrinsics cam = CameraIntrinsics::WithFocal(0.02);
  for (int k = 0; k < 100; ++k) {
    const Vec3 c(0, 0, rng.Uniform(20, 100));
    const Vec3 t(rng.Uniform(-60, 60), rng.Uniform(-60, 60), 0);
    GimbalAngles now;
    ASSERT_EQ(AimAtDirection(WorldFromPrimed().transpose() * (t - c), &now), ErrorCode::kOk);
    now.yaw += rng.Uniform(-0.03, 0.03);
    now.pitch += rng.Uniform(-0.03, 0.03);
    const Eigen::Vector2d uv = PixelOf(cam, c, GimbalRotation(now), t);
    GimbalAngles ref;
    ASSERT_EQ(AimFromImage(cam, uv, GimbalRotation(now), &ref), ErrorCode::kOk);
    EXPECT_DOUBLE_EQ(ref.roll, 0.0);
    const Eigen::Vector2d centred = PixelOf(cam, c, GimbalRotation(ref), t);
    EXPECT_LT((centred - Eigen::Vector2d(cam.u0_pix, cam.v0_pix)).norm(), 1e-6) << "seed " << seed << " k " << k;
  }
}

TEST(Aiming, InitialAimingFromCentralCamera) {
  // Body level with yaw 0.5 rad at 60 m; central camera at the body origin, tracking camera
  // 0.4 m forward and 0.1 m below it.
  const Mat3 body = RotZ(0.5);
  const Vec3 body_pos(5, -3, 60);
  const Vec3 off_c0(0, 0, -0.05), off_ci(0.4, 0.0, -0.15);
  CameraIntrinsics wide = CameraIntrinsics::WithFocal(2.8e-3);
  const Vec3 c0 = body_pos + body * off_c0;
  const Vec3 ci = body_pos + body * off_ci;
  const Vec3 t(40, 25, 0);
  CentralGimbalSolution g;
  ASSERT_EQ(CentralGimbalJoints(body, &g), ErrorCode::kOk);
  const Eigen::Vector2d uv = PixelOf(wide, c0, RotZ(g.camera_yaw), t);
  const Vec3 offset = CameraOffsetInCentralPrimed(body, off_c0, off_ci);
  GimbalAngles ref;
  Vec3 p_ci;
  ASSERT_EQ(AimFromCentral(wide, uv, c0.z(), g.camera_yaw, offset, &ref, &p_ci), ErrorCode::kOk);
  EXPECT_LT((p_ci - WorldFromPrimed().transpose() * (t - ci)).norm(), 1e-8);
  EXPECT_LT((GimbalRotation(ref) * Vec3::UnitZ() - (WorldFromPrimed().transpose() * (t - ci)).normalized()).norm(), 1e-10);
}

}  // namespace
}  // namespace swarmtrack::chameleon
