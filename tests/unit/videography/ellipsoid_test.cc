#include "swarmtrack/videography/ellipsoid.h"

#include <gtest/gtest.h>

#include <cmath>

#include "swarmtrack/core/random.h"

namespace swarmtrack::videography {
namespace {

Mat3 RandomRotation(Rng& rng) {
  Eigen::Quaterniond q(rng.Normal(), rng.Normal(), rng.Normal(), rng.Normal());
  return q.normalized().toRotationMatrix();
}

Ellipsoid RandomEllipsoid(Rng& rng) {
  Ellipsoid e;
  e.centre = Vec3(rng.Uniform(-5, 5), rng.Uniform(-5, 5), rng.Uniform(-2, 2));
  e.semi_axes = Vec3(rng.Uniform(0.3, 3), rng.Uniform(0.3, 3), rng.Uniform(0.3, 3));
  e.rotation = RandomRotation(rng);
  return e;
}

TEST(Ellipsoid, RayHitHandComputed) {
  // Unit sphere at the origin seen from x = -3 along +x: enters at s = 2.
  Ellipsoid sphere;
  ASSERT_TRUE(sphere.RayHit(Vec3(-3, 0, 0), Vec3(1, 0, 0)).has_value());
  EXPECT_NEAR(*sphere.RayHit(Vec3(-3, 0, 0), Vec3(1, 0, 0)), 2.0, 1e-12);
  // A non-unit direction scales s: the same point at s = 1 for |dir| = 2.
  EXPECT_NEAR(*sphere.RayHit(Vec3(-3, 0, 0), Vec3(2, 0, 0)), 1.0, 1e-12);
  EXPECT_FALSE(sphere.RayHit(Vec3(-3, 0, 0), Vec3(-1, 0, 0)).has_value());    // pointing away
  EXPECT_FALSE(sphere.RayHit(Vec3(-3, 1.01, 0), Vec3(1, 0, 0)).has_value());  // passes beside
  EXPECT_DOUBLE_EQ(*sphere.RayHit(Vec3(0.5, 0, 0), Vec3(1, 0, 0)), 0.0);      // starts inside

  // Semi-axes (2, 1, 1) turned 90° about z, centred at (5, 0, 0): along world x its extent is 1,
  // along world y it is 2.
  const Ellipsoid e = Ellipsoid::FromYaw(Vec3(5, 0, 0), Vec3(2, 1, 1), kPi / 2);
  EXPECT_NEAR(*e.RayHit(Vec3(0, 0, 0), Vec3(1, 0, 0)), 4.0, 1e-12);
  EXPECT_NEAR(*e.RayHit(Vec3(5, -10, 0), Vec3(0, 1, 0)), 8.0, 1e-12);
  // A ray at height 0.8 along x: (z/1)^2 + (x-5)^2 = 1 -> x = 5 - 0.6.
  EXPECT_NEAR(*e.RayHit(Vec3(0, 0, 0.8), Vec3(1, 0, 0)), 4.4, 1e-12);
}

TEST(Ellipsoid, IsValidNamesTheField) {
  std::string why;
  Ellipsoid e;
  EXPECT_TRUE(e.IsValid(&why));
  e.semi_axes = Vec3(1, 0, 1);
  EXPECT_FALSE(e.IsValid(&why));
  EXPECT_NE(why.find("semi_axes"), std::string::npos) << why;
  e = Ellipsoid();
  e.centre.x() = kNaN;
  EXPECT_FALSE(e.IsValid(&why));
  EXPECT_NE(why.find("centre"), std::string::npos) << why;
  e = Ellipsoid();
  e.rotation(0, 0) = 2.0;
  EXPECT_FALSE(e.IsValid(&why));
  EXPECT_NE(why.find("rotation"), std::string::npos) << why;
}

// Reference: the minimum level |E(p)|^2 over 4001 points spaced evenly along the segment. Cases
// within 2 % of tangency are left out (the sampled minimum is only approximate there).
TEST(Ellipsoid, SegmentIntersectsMatchesDenseSampling) {
  const std::uint64_t seed = 801;
  Rng rng(seed);
  int hits = 0, misses = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Ellipsoid e = RandomEllipsoid(rng);
    const Vec3 a(rng.Uniform(-8, 8), rng.Uniform(-8, 8), rng.Uniform(-4, 4));
    const Vec3 b(rng.Uniform(-8, 8), rng.Uniform(-8, 8), rng.Uniform(-4, 4));
    double min_level = 1e300;
    for (int k = 0; k <= 4000; ++k) min_level = std::min(min_level, e.Level(a + (b - a) * (k / 4000.0)));
    if (std::abs(min_level - 1.0) < 0.02) continue;
    const bool reference = min_level < 1.0;
    ASSERT_EQ(e.SegmentIntersects(a, b), reference) << "seed " << seed << " trial " << trial;
    (reference ? hits : misses)++;
    // Ray hit consistent with the segment: the segment is cut iff the ray from a enters within |b - a|.
    const auto s = e.RayHit(a, (b - a).normalized());
    ASSERT_EQ(s.has_value() && *s <= (b - a).norm(), reference) << "seed " << seed << " trial " << trial;
    if (s.has_value() && *s > 0.0) {
      EXPECT_NEAR(e.Level(a + *s * (b - a).normalized()), 1.0, 1e-9) << "seed " << seed;
    }
  }
  EXPECT_GT(hits, 200);
  EXPECT_GT(misses, 200);
}

TEST(Ellipsoid, MarginContainsEveryPointWithinTheMargin) {
  const std::uint64_t seed = 802;
  Rng rng(seed);
  for (int trial = 0; trial < 2000; ++trial) {
    const Ellipsoid e = RandomEllipsoid(rng);
    const double margin = rng.Uniform(0.0, 2.0);
    // A surface point with its outward normal, pushed out by up to the margin.
    const Vec3 u = Vec3(rng.Normal(), rng.Normal(), rng.Normal()).normalized();
    const Vec3 x_body = e.semi_axes.cwiseProduct(u);
    const Vec3 n_body = u.cwiseQuotient(e.semi_axes).normalized();
    const Vec3 p = e.centre + e.rotation * (x_body + rng.Uniform(0.0, 0.999) * margin * n_body);
    ASSERT_TRUE(e.Contains(p, margin)) << "seed " << seed << " trial " << trial;
    // Along the outward normal the surface point stays the closest one (convexity): the distance
    // is exactly the push, and a push beyond the margin is not contained.
    const double push = margin * 1.01 + 0.01;
    const Vec3 far = e.centre + e.rotation * (x_body + push * n_body);
    ASSERT_NEAR(e.DistanceOutside(far), push, 1e-9) << "seed " << seed << " trial " << trial;
    ASSERT_FALSE(e.Contains(far, margin)) << "seed " << seed << " trial " << trial;
  }
  Ellipsoid sphere;
  EXPECT_TRUE(sphere.Contains(Vec3(0.99, 0, 0)));
  EXPECT_FALSE(sphere.Contains(Vec3(1.2, 0, 0)));
  EXPECT_TRUE(sphere.Contains(Vec3(1.2, 0, 0), 0.25));
}

}  // namespace
}  // namespace swarmtrack::videography
