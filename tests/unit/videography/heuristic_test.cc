#include "swarmtrack/videography/heuristic.h"

#include <gtest/gtest.h>

#include <cmath>

#include "swarmtrack/test_support/result.h"

namespace swarmtrack::videography {
namespace {

// Target driving north at 1 m/s along x = 0, 41 steps of 0.5 s (0..20 s).
Trajectory North() {
  Trajectory t;
  t.dt_s = 0.5;
  for (int k = 0; k <= 40; ++k) t.xy.emplace_back(0.0, 0.5 * k);
  return t;
}

TEST(Heuristic, RayCastStopsAtRhoOrTheFirstObstacle) {
  Ellipsoid s;
  s.centre = Vec3(5, 0, 0);
  double d = 0;
  EXPECT_TRUE(RayCast(Vec3::Zero(), Vec3::UnitX(), 10, {s}, &d).isApprox(Vec3(4, 0, 0)));
  EXPECT_DOUBLE_EQ(d, 4.0);
  EXPECT_TRUE(RayCast(Vec3::Zero(), Vec3::UnitX(), 3, {s}, &d).isApprox(Vec3(3, 0, 0)));
  Ellipsoid nearer = s;
  nearer.centre = Vec3(2.5, 0, 0);
  RayCast(Vec3::Zero(), Vec3::UnitX(), 10, {s, nearer}, &d);
  EXPECT_DOUBLE_EQ(d, 1.5);
}

TEST(Heuristic, FreeSpaceCostIsTheDiscontinuityTerm) {
  Shot shot;
  shot.psi_rad = -kPi / 2;  // right of a northbound target: +x
  shot.rho_m = 5;
  const ShotPath p = ComputeShotPath(shot, North(), {}, 0.3);
  for (std::size_t k = 0; k < p.xhat.size(); ++k) {
    EXPECT_TRUE(p.xhat[k].isApprox(Vec3(5, 0.5 * static_cast<double>(k), 0), 1e-12));
    EXPECT_NEAR(p.h_vid[k], 0.0, 1e-12);
    EXPECT_NEAR(p.h_fine[k], 0.3 * 1.0, 1e-12);  // q_dis |v|^2, v = 1 m/s
  }
}

TEST(Heuristic, ShotCostIsTheWindowMeanOfTheBlockedDistance) {
  Shot shot;
  shot.psi_rad = -kPi / 2;
  shot.rho_m = 5;
  shot.t0_s = 2;
  shot.tf_s = 18;
  shot.tau_s = 3;
  Ellipsoid s;
  s.centre = Vec3(3, 10, 0);  // unit sphere beside the road at y = 10
  const Trajectory t = North();
  const auto computed = ComputeShotHeuristic(shot, {t, t}, t, {s}, 0.0);
  ASSERT_TRUE(test::Ok(computed));
  const ShotHeuristic& h = *computed;
  ASSERT_EQ(h.start_s.front(), 2.0);
  ASSERT_EQ(h.start_s.back(), 15.0);
  ASSERT_EQ(h.duration_steps, 6u);
  // Reference by hand: at y the ray x -> +inf from (0, y) enters the sphere at x = 3 - sqrt(1 - (y-10)^2).
  for (std::size_t i = 0; i < h.start_s.size(); ++i) {
    double sum = 0.0;
    for (int k = 0; k <= 6; ++k) {
      const double y = h.start_s[i] + 0.5 * k;  // 1 m/s
      const double dy = y - 10.0;
      sum += std::abs(dy) <= 1.0 ?  // tangent rays touch the closed solid
                 5.0 - (3.0 - std::sqrt(1.0 - dy * dy))
                                 : 0.0;
    }
    EXPECT_NEAR(h.h_shot[i], sum / 7.0, 1e-9) << "start " << h.start_s[i];
  }
  // The reference path x̃ equals x̂ here (every sample is the mean).
  EXPECT_TRUE(h.reference[20].isApprox(h.paths[0].xhat[20], 1e-12));
  // A window that does not fit is an error.
  shot.t0_s = 19;
  shot.tf_s = 30;
  const std::string why = test::Why(ComputeShotHeuristic(shot, {t}, t, {s}, 0.0));
  EXPECT_NE(why.find("window"), std::string::npos) << why;
}

TEST(Heuristic, ImportanceSamplingFavoursLowCost) {
  const std::uint64_t seed = 806;
  Rng rng(seed);
  std::vector<double> h;
  for (int i = 0; i < 10; ++i) h.push_back(10.0 - std::abs(i - 6.0));  // lowest (4) at 0, highest (10) at 6
  std::vector<int> count(10, 0);
  for (int draw = 0; draw < 3000; ++draw) {
    const auto idx = ImportanceSampleStarts(h, 3, rng);
    ASSERT_EQ(idx.size(), 3u);
    ASSERT_TRUE(std::is_sorted(idx.begin(), idx.end()));
    ASSERT_TRUE(std::adjacent_find(idx.begin(), idx.end()) == idx.end()) << "duplicates";
    ASSERT_EQ(idx.front(), 0u) << "the best start is always kept";
    for (auto i : idx) ++count[i];
  }
  // h[1] = 5 < h[3] = 7 < h[6] = 10: lower cost, drawn more often.
  EXPECT_GT(count[1], count[3]) << "seed " << seed;
  EXPECT_GT(count[3], count[6]) << "seed " << seed;
  EXPECT_EQ(ImportanceSampleStarts(h, 20, rng).size(), 10u);
}

TEST(Heuristic, TransitionCostHandComputed) {
  ShotHeuristic a, b;
  a.duration_steps = 2;
  a.paths.resize(2);
  b.paths.resize(2);
  for (auto* h : {&a, &b}) {
    for (auto& p : h->paths) p.xhat.assign(20, Vec3::Zero());
  }
  // Sample 0: 3 m apart, sample 1: 5 m apart, between the end of a (step 2 + 2 = 4) and step 8 of b.
  a.paths[0].xhat[4] = Vec3(0, 0, 0);
  b.paths[0].xhat[8] = Vec3(3, 0, 0);
  a.paths[1].xhat[4] = Vec3(0, 0, 0);
  b.paths[1].xhat[8] = Vec3(0, 4, 3);
  const TransitionWeights w{100.0, 1.0};
  // dt 0.5 s, 4 steps = 2 s at 2 m/s: d_max = 4 m. Sample 0: sqrt(0 + 9) = 3; sample 1: sqrt(100 + 25).
  EXPECT_NEAR(TransitionCost(a, 2, b, 8, 0.5, 2.0, w), (3.0 + std::sqrt(125.0)) / 2, 1e-12);
  // Faster drone: both feasible, H = mean d = 4.
  EXPECT_NEAR(TransitionCost(a, 2, b, 8, 0.5, 10.0, w), 4.0, 1e-12);
}

}  // namespace
}  // namespace swarmtrack::videography
