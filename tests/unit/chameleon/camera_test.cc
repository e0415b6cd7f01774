#include "swarmtrack/chameleon/camera.h"

#include <gtest/gtest.h>

#include "swarmtrack/core/random.h"

namespace swarmtrack::chameleon {
namespace {

TEST(Camera, IntrinsicMatrixFromSensor) {
  CameraIntrinsics c;
  c.sensor_width_m = 8e-3;
  c.sensor_height_m = 6e-3;
  c.n_pix_w = 4000;
  c.n_pix_h = 2000;
  c.focal_m = 0.05;
  c.skew = 0.01;
  c.u0_pix = 2010;
  c.v0_pix = 990;
  // rho_w = 2e-6 m/pix, rho_h = 3e-6 m/pix -> f_w = 25000 pix, f_h = 16666.7 pix.
  const Mat3 a = c.Matrix();
  EXPECT_NEAR(a(0, 0), 25000.0, 1e-9);
  EXPECT_NEAR(a(1, 1), 50000.0 / 3.0, 1e-9);
  EXPECT_NEAR(a(0, 1), 250.0, 1e-9);
  EXPECT_DOUBLE_EQ(a(0, 2), 2010.0);
  EXPECT_DOUBLE_EQ(a(1, 2), 990.0);
  EXPECT_DOUBLE_EQ(a(2, 2), 1.0);
  EXPECT_DOUBLE_EQ(a(1, 0), 0.0);
}

TEST(Camera, ProjectKnownPoint) {
  CameraIntrinsics c;  // defaults: 6.17 x 4.55 mm, 4000 x 3000, f = 50 mm
  Eigen::Vector2d uv;
  ASSERT_EQ(Project(c, Vec3(0, 0, 10), &uv), ErrorCode::kOk);
  EXPECT_NEAR(uv.x(), c.u0_pix, 1e-9);
  EXPECT_NEAR(uv.y(), c.v0_pix, 1e-9);
  // 1 m right at 100 m depth: u = u0 + f_w / 100.
  ASSERT_EQ(Project(c, Vec3(1, 0, 100), &uv), ErrorCode::kOk);
  EXPECT_NEAR(uv.x(), c.u0_pix + c.FocalWidthPix() / 100.0, 1e-9);
  EXPECT_EQ(Project(c, Vec3(1, 0, -1), &uv), ErrorCode::kBehindCamera);
  EXPECT_EQ(Project(c, Vec3(1, 0, 0), &uv), ErrorCode::kBehindCamera);
}

TEST(Camera, ProjectionBackProjectionRoundTrip) {
  const std::uint64_t seed = 20240611;
  Rng rng(seed);
  CameraIntrinsics c;
  c.skew = 0.002;
  for (int k = 0; k < 1000; ++k) {
    const Vec3 p(rng.Uniform(-50, 50), rng.Uniform(-50, 50), rng.Uniform(1, 300));
    Eigen::Vector2d uv;
    ASSERT_EQ(Project(c, p, &uv), ErrorCode::kOk);
    const Vec3 m = BackProject(c, uv);
    EXPECT_DOUBLE_EQ(m.z(), 1.0);
    EXPECT_LT((p.z() * m - p).norm(), 1e-9 * p.norm()) << "seed " << seed << " k " << k;
    EXPECT_LT((BackProjectUnit(c, uv) - p.normalized()).norm(), 1e-12) << "seed " << seed;
    Eigen::Vector2d uv2;
    ASSERT_EQ(Project(c, m, &uv2), ErrorCode::kOk);
    EXPECT_LT((uv2 - uv).norm(), 1e-8);
  }
}

TEST(Camera, IsValidNamesField) {
  CameraIntrinsics c;
  std::string why;
  EXPECT_TRUE(c.IsValid(&why));
  c.focal_m = 0;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("focal_m"), std::string::npos);
  c = CameraIntrinsics{};
  c.n_pix_h = 0;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("n_pix_h"), std::string::npos);
  c = CameraIntrinsics{};
  c.u0_pix = kNaN;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("u0_pix"), std::string::npos);
}

TEST(Frames, PrimedFrameIsRotXPi) {
  EXPECT_LT((WorldFromPrimed() - RotX(kPi)).norm(), 1e-15);
  // W' z points down, y south.
  EXPECT_LT((WorldFromPrimed() * Vec3::UnitZ() - Vec3(0, 0, -1)).norm(), 0.0 + 1e-15);
  EXPECT_LT((WorldFromPrimed() * Vec3::UnitY() - Vec3(0, -1, 0)).norm(), 1e-15);
  EXPECT_NEAR(BodyYaw(RotZ(0.7) * RotY(0.2) * RotX(-0.1)), 0.7, 1e-12);
  BodyPose pose;
  pose.position_w = Vec3(1, 2, 30);
  pose.rotation_w_b = RotZ(kPi / 2);
  EXPECT_LT((pose.CameraPosition(Vec3(0.5, 0, 0)) - Vec3(1, 2.5, 30)).norm(), 1e-12);
}

}  // namespace
}  // namespace swarmtrack::chameleon
