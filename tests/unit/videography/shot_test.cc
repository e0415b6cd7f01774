#include "swarmtrack/videography/shot.h"

#include <gtest/gtest.h>

#include <cmath>

#include "swarmtrack/core/random.h"

namespace swarmtrack::videography {
namespace {

TEST(Shot, IsValidNamesTheField) {
  std::string why;
  Shot s;
  ASSERT_TRUE(s.IsValid(&why)) << why;
  struct Case {
    const char* field;
    void (*edit)(Shot&);
  };
  const Case cases[] = {
      {"theta_deg", [](Shot& x) { x.theta_rad = 2.0; }},
      {"psi_deg", [](Shot& x) { x.psi_rad = kNaN; }},
      {"rho_m", [](Shot& x) { x.rho_m = 0.0; }},
      {"cx", [](Shot& x) { x.cx = 3.0; }},
      {"cy", [](Shot& x) { x.cy = -2.5; }},
      {"t0_s", [](Shot& x) { x.t0_s = -1.0; }},
      {"tf_s", [](Shot& x) { x.tf_s = x.t0_s; }},
      {"tau_s", [](Shot& x) { x.tau_s = 11.0; }},
      {"tau_s", [](Shot& x) { x.tau_s = 0.0; }},
  };
  for (const Case& c : cases) {
    Shot bad;
    c.edit(bad);
    EXPECT_FALSE(bad.IsValid(&why)) << c.field;
    EXPECT_EQ(why.rfind(c.field, 0), 0u) << "expected '" << c.field << "' first in: " << why;
  }
}

TEST(Viewpoint, DesiredDirectionHandComputed) {
  Shot s;
  s.theta_rad = 0.0;
  s.psi_rad = kPi / 2;
  EXPECT_TRUE(DesiredDirection(s, 0.0).isApprox(Vec3(0, 1, 0), 1e-12));
  s.theta_rad = DegToRad(30);
  s.psi_rad = 0.0;
  EXPECT_TRUE(DesiredDirection(s, kPi / 2).isApprox(Vec3(0, std::sqrt(3.0) / 2, 0.5), 1e-12));
  s.psi_rad = kPi;  // behind a target heading east: west of it
  EXPECT_NEAR(DesiredDirection(s, 0.0).x(), -std::sqrt(3.0) / 2, 1e-12);
}

TEST(Viewpoint, CostsHandComputed) {
  EXPECT_NEAR(CImage(Vec3(0, 0, 5), 0, 0), 0.0, 1e-12);
  // 45° off axis: |(0,0,1) - (1,0,1)/sqrt2| = sqrt(2 - sqrt2).
  EXPECT_NEAR(CImage(Vec3(1, 0, 1), 0, 0), std::sqrt(2 - std::sqrt(2.0)), 1e-12);
  // Desired at (1, 0) in the image, seen there: 0.
  EXPECT_NEAR(CImage(Vec3(3, 0, 3), 1, 0), 0.0, 1e-12);
  EXPECT_NEAR(CScale(Vec3(3, 4, 0), 4.0), 1.0, 1e-12);
  EXPECT_NEAR(CScale(Vec3(3, 4, 0), 7.0), 2.0, 1e-12);
  // Camera on +x of the target looking back (r_ct = -x) and desired +x: 0; desired +y: sqrt2.
  EXPECT_NEAR(CAngle(Vec3(-2, 0, 0), Vec3(1, 0, 0)), 0.0, 1e-12);
  EXPECT_NEAR(CAngle(Vec3(-2, 0, 0), Vec3(0, 3, 0)), std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(CAngle(Vec3(-2, 0, 0), Vec3(-1, 0, 0)), 2.0, 1e-12);
}

TEST(Viewpoint, OcclusionHandComputed) {
  Ellipsoid sphere;
  sphere.centre = Vec3(5, 0, 0);
  // Straight behind the obstacle: a = (5,0,0), b = (10,0,0): d_v = 50 / sqrt(625 - 25).
  const double behind = 50.0 / std::sqrt(600.0);
  OcclusionTerm t = OcclusionDv(Vec3::Zero(), Vec3(10, 0, 0), sphere);
  EXPECT_FALSE(t.guarded);
  EXPECT_NEAR(t.d_v, behind, 1e-12);
  EXPECT_NEAR(COcclusion(Vec3::Zero(), Vec3(10, 0, 0), {sphere}), behind * behind, 1e-12);
  // 3 m off the axis: d_v = behind - 3 < 0, no cost.
  t = OcclusionDv(Vec3::Zero(), Vec3(10, 3, 0), sphere);
  EXPECT_NEAR(t.d_v, behind - 3.0, 1e-12);
  EXPECT_EQ(COcclusion(Vec3::Zero(), Vec3(10, 3, 0), {sphere}), 0.0);
  // In front of the obstacle (a·b/|a| = 3 < |a| - 1 = 4): guarded, cost 0.
  t = OcclusionDv(Vec3::Zero(), Vec3(3, 0, 0), sphere);
  EXPECT_TRUE(t.guarded);
  EXPECT_EQ(t.d_v, 0.0);
  // The same geometry scaled by 2 in every axis gives the same d_v (it lives in unit coordinates).
  Ellipsoid big;
  big.centre = Vec3(10, 0, 0);
  big.semi_axes = Vec3(2, 2, 2);
  EXPECT_NEAR(OcclusionDv(Vec3::Zero(), Vec3(20, 0, 0), big).d_v, behind, 1e-12);
  // Two obstacles on the line add up.
  Ellipsoid second = sphere;
  second.centre = Vec3(0, 5, 0);
  EXPECT_NEAR(COcclusion(Vec3::Zero(), Vec3(10, 0, 0), {sphere, second}), behind * behind, 1e-12);
  EXPECT_NEAR(COcclusion(Vec3(5, 5, 0), Vec3(5, -5, 0), {sphere, second}),
              std::pow(OcclusionDv(Vec3(5, 5, 0), Vec3(5, -5, 0), sphere).d_v, 2), 1e-12);
  // Camera inside the obstacle.
  t = OcclusionDv(Vec3(5.1, 0, 0), Vec3(10, 0, 0), sphere);
  EXPECT_TRUE(t.camera_inside);
  EXPECT_GT(t.d_v, 0.0);
}

// c_occlusion against the brute-force question "does the segment camera-target meet the solid
// ellipsoid?" on seeded random samples. In the obstacle's unit coordinates (a = camera -> centre,
// b = camera -> target, s = a·b/|a| the target's distance along the axis), d_v > 0 says the target
// is inside the tangent cone from the camera with s > |a| - 1 (the near pole of the sphere).
//  - Must agree: (1) whenever the segment is cut, d_v > 0 (the sphere lies inside the cone and
//    beyond s = |a| - 1); (2) when d_v > 0 and s >= (|a|^2 - 1)/|a| (past the plane of the tangent
//    circle), the segment is cut (the ray entered the sphere before reaching the target); (3) when
//    d_v <= 0 the segment is not cut.
//  - May differ: d_v > 0 with |a| - 1 < s < (|a|^2 - 1)/|a| and the target still in front of the
//    sphere's surface, off the axis: the paper's guard is the axial distance to the near pole, so
//    the cost flags a thin band in front of the obstacle as occluded (conservative, one-sided).
// Samples within 1e-9 of either boundary are left out.
TEST(Viewpoint, OcclusionAgreesWithSegmentTest) {
  const std::uint64_t seed = 803;
  Rng rng(seed);
  int cut = 0, clear = 0, band_differences = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    Ellipsoid e;
    e.centre = Vec3(rng.Uniform(-5, 5), rng.Uniform(-5, 5), rng.Uniform(0, 3));
    e.semi_axes = Vec3(rng.Uniform(0.5, 3), rng.Uniform(0.5, 3), rng.Uniform(0.5, 3));
    e.rotation =
        Eigen::Quaterniond(rng.Normal(), rng.Normal(), rng.Normal(), rng.Normal()).normalized().toRotationMatrix();
    const Vec3 camera(rng.Uniform(-12, 12), rng.Uniform(-12, 12), rng.Uniform(-4, 8));
    if (e.Level(camera) <= 1.0) continue;
    // Targets spread around the line through the obstacle so that both outcomes are common.
    const Vec3 target = camera + rng.Uniform(0.0, 3.0) * (e.centre - camera) +
                        Vec3(rng.Normal(), rng.Normal(), rng.Normal()) * e.semi_axes.maxCoeff();
    const OcclusionTerm term = OcclusionDv(camera, target, e);
    if (!term.guarded && std::abs(term.d_v) < 1e-9) continue;
    const Vec3 a = e.ToUnitVector(e.centre - camera);
    const Vec3 b = e.ToUnitVector(target - camera);
    const double na = a.norm();
    const double s = a.dot(b) / na;
    if (std::abs(s - (na - 1.0)) < 1e-9) continue;
    const bool segment_cut = e.SegmentIntersects(camera, target);
    const bool flagged = term.d_v > 0.0;
    (segment_cut ? cut : clear)++;
    if (segment_cut) {
      ASSERT_TRUE(flagged) << "seed " << seed << " trial " << trial << " (1)";
    }
    if (!flagged) {
      ASSERT_FALSE(segment_cut) << "seed " << seed << " trial " << trial << " (3)";
    }
    if (flagged && s >= (na * na - 1.0) / na) {
      ASSERT_TRUE(segment_cut) << "seed " << seed << " trial " << trial << " (2)";
    }
    if (flagged && !segment_cut) {
      ++band_differences;
      EXPECT_GT(s, na - 1.0);
      EXPECT_LT(s, (na * na - 1.0) / na);
    }
    // The cost is the square of the positive part (and 0 when guarded).
    ASSERT_DOUBLE_EQ(COcclusion(camera, target, {e}), flagged ? term.d_v * term.d_v : 0.0);
  }
  EXPECT_GT(cut, 2000) << "seed " << seed;
  EXPECT_GT(clear, 2000) << "seed " << seed;
  std::cout << "seed " << seed << ": " << cut << " cut, " << clear << " clear, " << band_differences
            << " flagged in the band in front of the obstacle\n";
}

}  // namespace
}  // namespace swarmtrack::videography
