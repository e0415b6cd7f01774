#include "swarmtrack/chameleon/positioning.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "swarmtrack/core/random.h"

namespace swarmtrack::chameleon {
namespace {

PositioningProblem FourSymmetric() {
  PositioningProblem pb;
  pb.targets = {{50, 0, 0}, {-50, 0, 0}, {0, 50, 0}, {0, -50, 0}};
  pb.focal_m = {0.05, 0.05, 0.05, 0.05};
  pb.h_min = 10;
  pb.h_max = 100;
  return pb;
}

PositioningProblem RandomProblem(Rng& rng, std::size_t n, bool unequal) {
  PositioningProblem pb;
  for (std::size_t i = 0; i < n; ++i) {
    pb.targets.emplace_back(rng.Uniform(-80, 80), rng.Uniform(-80, 80), 0.0);
    pb.focal_m.push_back(unequal ? (rng.Bernoulli(0.5) ? 0.02 : 0.05) + rng.Uniform(0, 0.03) : 0.05);
  }
  pb.h_min = 10;
  pb.h_max = rng.Uniform(60, 200);
  pb.r_lim = 1.66e-4;
  return pb;
}

double Rel(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

TEST(Problem, IsValidNamesTheBadField) {
  std::string why;
  PositioningProblem pb = FourSymmetric();
  EXPECT_TRUE(pb.IsValid(&why)) << why;
  auto expect_bad = [&](PositioningProblem p, const std::string& field) {
    std::string w;
    EXPECT_FALSE(p.IsValid(&w));
    EXPECT_NE(w.find(field), std::string::npos) << "message '" << w << "' lacks '" << field << "'";
  };
  { auto p = pb; p.h_min = 100; expect_bad(p, "h_min"); }
  { auto p = pb; p.h_max = kNaN; expect_bad(p, "h_max"); }
  { auto p = pb; p.h_min = 0; expect_bad(p, "h_min"); }
  { auto p = pb; p.targets[2].z() = 10; expect_bad(p, "targets[2]"); }
  { auto p = pb; p.targets[1].x() = kNaN; expect_bad(p, "targets[1]"); }
  { auto p = pb; p.targets[3] = p.targets[0]; expect_bad(p, "coincide"); }
  { auto p = pb; p.focal_m.pop_back(); expect_bad(p, "focal_m"); }
  { auto p = pb; p.focal_m[1] = -0.05; expect_bad(p, "focal_m[1]"); }
  { auto p = pb; p.weights = {1, 1}; expect_bad(p, "weights"); }
  { auto p = pb; p.weights = {1, 1, 0, 1}; expect_bad(p, "weights[2]"); }
  { auto p = pb; p.gamma_lim_rad = 2.0; expect_bad(p, "gamma_lim"); }
  { auto p = pb; p.r_lim = 0.01; expect_bad(p, "r_lim"); }  // f - r_lim h_min < 0
  { auto p = pb; p.targets.clear(); p.focal_m.clear(); expect_bad(p, "targets"); }
  // SolvePositioning reports the same reason instead of throwing.
  auto p = pb;
  p.h_max = 5;
  const auto r = SolvePositioning(p, Strategy::kOptUniform);
  EXPECT_EQ(r.status, ErrorCode::kInvalidInput);
  EXPECT_NE(r.message.find("h_min"), std::string::npos);
}

TEST(Problem, DefaultsFollowThePaper) {
  const PositioningProblem pb = FourSymmetric();
  EXPECT_NEAR(pb.RLim(), 0.05 / 10 / 30, 1e-15);  // 1.667e-4
  EXPECT_NEAR(pb.EpsGamma(), 1.0 / std::pow(std::tan(DegToRad(70)), 2), 1e-15);
  EXPECT_NEAR(pb.EpsD(), pb.RLim() * pb.RLim(), 1e-20);
}

TEST(Index, HandComputedValues) {
  const PositioningProblem pb = FourSymmetric();
  const Vec3 p(0, 0, 50);
  // Target 0: d = sqrt(50^2 + 50^2), tan^2 gamma = 1.
  const double rl = pb.RLim();
  const double a = 0.05 - rl * 10;
  const double d = std::sqrt(5000.0);
  const double j0 = 0.5 * rl * rl * (d - 10) * (d - 10) / (a * a) + 0.5 * pb.EpsGamma();
  EXPECT_NEAR(TargetIndex(pb, 0, p), j0, 1e-15);
  EXPECT_NEAR(UniformIndex(pb, p), 4 * j0, 1e-14);
  EXPECT_NEAR(MinMaxIndex(pb, p), j0, 1e-15);
  const auto m = EvaluateTargets(pb, p);
  EXPECT_NEAR(m[0].optical_range, d / 0.05, 1e-9);
  EXPECT_NEAR(m[0].verticality_rad, kPi / 4, 1e-12);
  const auto s = Summarise(m);
  EXPECT_NEAR(s.mean_j, j0, 1e-15);
  EXPECT_NEAR(s.max_verticality_rad, kPi / 4, 1e-12);
  // Not above a target: infinite.
  EXPECT_TRUE(std::isinf(TargetIndex(pb, 0, Vec3(0, 0, 0))));
}

// §4.2.2: four targets at (+-50, 0, 0), (0, +-50, 0), f = 50 mm, h in [10, 100] m. The paper
// reports the optimum at h = 74.8 m; we find 74.80 m (r_lim = r_max / 30 = 1.667e-4).
TEST(Reproduction, Section422OptimumAltitude) {
  const PositioningProblem pb = FourSymmetric();
  const auto r = SolvePositioning(pb, Strategy::kOptUniform);
  ASSERT_EQ(r.status, ErrorCode::kOk) << r.message;
  std::cout << "[§4.2.2] ours: h* = " << r.position.z() << " m at (" << r.position.x() << ", "
            << r.position.y() << "), J = " << r.index << "; paper: h* = 74.8 m\n";
  EXPECT_NEAR(r.position.z(), 74.8, 0.05);
  EXPECT_NEAR(r.position.x(), 0.0, 1e-6);
  EXPECT_NEAR(r.position.y(), 0.0, 1e-6);
  // Also with eight targets on the same circle (the paper: same optimum for any symmetric set).
  PositioningProblem p8 = pb;
  p8.targets.clear();
  p8.focal_m.assign(8, 0.05);
  for (int k = 0; k < 8; ++k) p8.targets.emplace_back(50 * std::cos(k * kPi / 4), 50 * std::sin(k * kPi / 4), 0);
  const auto r8 = SolvePositioning(p8, Strategy::kOptUniform);
  EXPECT_NEAR(r8.position.z(), r.position.z(), 1e-4);
  // The brute-force grid agrees.
  const Vec3 b = BruteForceMinimum(pb, false);
  EXPECT_NEAR(b.z(), r.position.z(), 1e-4);
}

TEST(Analytic, EqualFocalClosedForm) {
  // Equal focal lengths (end of App. B): centroid and h = [eps_g (f / r_lim - h_min)^2 tr V]^(1/4).
  // (The §4.2.3 summary writes eps_g / eps_d in front, which double-counts eps_d = r_lim^2.)
  const PositioningProblem pb = FourSymmetric();
  Vec3 p;
  ASSERT_EQ(AnalyticUnconstrained(pb, &p), ErrorCode::kOk);
  const double trv = 2500.0;  // var(x) + var(y) = 1250 + 1250
  const double h = std::pow(pb.EpsGamma() * std::pow(0.05 / pb.RLim() - 10.0, 2) * trv, 0.25);
  EXPECT_NEAR(p.z(), h, 1e-9);
  EXPECT_NEAR(p.x(), 0, 1e-12);
  EXPECT_NEAR(p.y(), 0, 1e-12);
}

TEST(Analytic, StationaryPointOfApproximateIndexUnequalFocals) {
  const std::uint64_t seed = 424242;
  Rng rng(seed);
  for (int k = 0; k < 50; ++k) {
    PositioningProblem pb = RandomProblem(rng, 2 + static_cast<std::size_t>(k % 7), true);
    pb.h_max = 1e4;  // unconstrained check
    if (k % 3 == 0) {
      pb.weights.clear();
      for (std::size_t i = 0; i < pb.size(); ++i) pb.weights.push_back(rng.Uniform(0.2, 2.0));
    }
    Vec3 p;
    ASSERT_EQ(AnalyticUnconstrained(pb, &p), ErrorCode::kOk) << "seed " << seed << " k " << k;
    // Central differences of J' vanish at the closed-form point.
    const double j = ApproximateIndex(pb, p);
    for (int ax = 0; ax < 3; ++ax) {
      Vec3 e = Vec3::Zero();
      e[ax] = 1e-3;
      const double g = (ApproximateIndex(pb, p + e) - ApproximateIndex(pb, p - e)) / 2e-3;
      EXPECT_LT(std::abs(g), 1e-7 * std::max(1.0, j)) << "seed " << seed << " k " << k << " axis " << ax;
    }
  }
}

TEST(OptUniform, MatchesBruteForceAndAnalyticIsClose) {
  const std::uint64_t seed = 31337;
  Rng rng(seed);
  for (int k = 0; k < 12; ++k) {
    PositioningProblem pb = RandomProblem(rng, 3 + static_cast<std::size_t>(k % 6), k % 2 == 1);
    const auto r = SolvePositioning(pb, Strategy::kOptUniform);
    ASSERT_EQ(r.status, ErrorCode::kOk) << "seed " << seed << " k " << k << ": " << r.message;
    const Vec3 b = BruteForceMinimum(pb, false);
    const double jb = UniformIndex(pb, b);
    EXPECT_LT(Rel(r.index, jb), 1e-6) << "seed " << seed << " k " << k;
    EXPECT_LE(r.index, jb * (1 + 1e-9)) << "seed " << seed << " k " << k;
    // The analytic approximation is a good warm start: within a few percent in index.
    const auto a = SolvePositioning(pb, Strategy::kAnalytic);
    ASSERT_EQ(a.status, ErrorCode::kOk);
    EXPECT_LT(Rel(a.index, r.index), 0.05) << "seed " << seed << " k " << k;
    EXPECT_LT((a.position - r.position).norm(), 0.15 * r.position.z()) << "seed " << seed << " k " << k;
    // No strategy beats the optimum.
    for (Strategy s : {Strategy::kNaiveUniform, Strategy::kNaiveConvexHull, Strategy::kAnalytic, Strategy::kOptMinMax})
      EXPECT_GE(UniformIndex(pb, SolvePositioning(pb, s).position), r.index * (1 - 1e-9));
  }
}

TEST(OptUniform, AltitudeBoundIsActive) {
  PositioningProblem pb = FourSymmetric();
  pb.h_max = 40;  // unconstrained optimum is 74.8 m
  const auto r = SolvePositioning(pb, Strategy::kOptUniform);
  ASSERT_EQ(r.status, ErrorCode::kOk);
  EXPECT_NEAR(r.position.z(), 40, 1e-9);
  // dJ/dz at z = h_min over a tight cluster is ~ rho^2 (c/2 - eps_g/h_min^2) / h_min: the lower
  // bound binds once h_min > sqrt(2 eps_g / c) (52 m here), so take h_min = 200 m.
  PositioningProblem close;
  close.targets = {{2, 0, 0}, {-2, 0, 0}, {0, 2, 0}};
  close.focal_m = {0.05, 0.05, 0.05};
  close.h_min = 200;
  close.h_max = 300;
  close.r_lim = 1.66e-4;
  const auto r2 = SolvePositioning(close, Strategy::kOptUniform);
  ASSERT_EQ(r2.status, ErrorCode::kOk);
  EXPECT_NEAR(r2.position.z(), 200, 1e-9);
  const auto m2 = SolvePositioning(close, Strategy::kOptMinMax);
  EXPECT_NEAR(m2.position.z(), 200, 1e-9);
}

TEST(OptMinMax, MatchesDenseGridBruteForce) {
  const std::uint64_t seed = 2718;
  Rng rng(seed);
  for (int k = 0; k < 12; ++k) {
    PositioningProblem pb = RandomProblem(rng, 3 + static_cast<std::size_t>(k % 6), k % 2 == 0);
    const auto r = SolvePositioning(pb, Strategy::kOptMinMax);
    ASSERT_EQ(r.status, ErrorCode::kOk) << "seed " << seed << " k " << k << ": " << r.message;
    const Vec3 b = BruteForceMinimum(pb, true);
    const double jb = MinMaxIndex(pb, b);
    // Never worse than the dense reference; where the reference is better it is by < 1e-6.
    EXPECT_LE(r.index, jb * (1 + 1e-6)) << "seed " << seed << " k " << k << " ours " << r.index << " grid " << jb;
    // (Where ours is lower than the grid the grid is just coarse on a min-max ridge: not checked.)
    for (Strategy s : {Strategy::kNaiveUniform, Strategy::kNaiveConvexHull, Strategy::kAnalytic, Strategy::kOptUniform})
      EXPECT_GE(MinMaxIndex(pb, SolvePositioning(pb, s).position), r.index * (1 - 1e-9));
  }
}

TEST(OptMinMax, SixTargetExampleOfFigure11) {
  // §4.2.4: the four targets plus (100,0,0) and (0,100,0). The min-max optimum is pulled
  // towards the two outliers, more than the uniform one.
  PositioningProblem pb = FourSymmetric();
  pb.targets.emplace_back(100, 0, 0);
  pb.targets.emplace_back(0, 100, 0);
  pb.focal_m.assign(6, 0.05);
  const auto mm = SolvePositioning(pb, Strategy::kOptMinMax);
  const auto un = SolvePositioning(pb, Strategy::kOptUniform);
  ASSERT_EQ(mm.status, ErrorCode::kOk);
  std::cout << "[Fig. 11] min-max optimum (" << mm.position.transpose() << "), uniform ("
            << un.position.transpose() << ")\n";
  EXPECT_NEAR(mm.position.x(), mm.position.y(), 1e-5);  // symmetric about x = y
  EXPECT_GT(mm.position.x(), un.position.x());
  // Several targets are active at the minimax point (equal J_i).
  const auto m = EvaluateTargets(pb, mm.position);
  int active = 0;
  for (const auto& t : m) active += std::abs(t.j - mm.index) < 1e-6 * mm.index;
  EXPECT_GE(active, 2);
}

TEST(Strategies, TrivialCases) {
  // One target: right above it at h_min (§4.1).
  PositioningProblem one;
  one.targets = {{12, -7, 0}};
  one.focal_m = {0.05};
  for (Strategy s : {Strategy::kAnalytic, Strategy::kOptUniform, Strategy::kOptMinMax}) {
    const auto r = SolvePositioning(one, s);
    ASSERT_EQ(r.status, ErrorCode::kOk) << StrategyName(s) << ": " << r.message;
    EXPECT_LT((r.position - Vec3(12, -7, 10)).norm(), 1e-4) << StrategyName(s);
  }
  // Two equal targets: over the midpoint for both optimisations.
  PositioningProblem two;
  two.targets = {{-30, 10, 0}, {50, 10, 0}};
  two.focal_m = {0.05, 0.05};
  const auto u = SolvePositioning(two, Strategy::kOptUniform);
  const auto m = SolvePositioning(two, Strategy::kOptMinMax);
  EXPECT_NEAR(u.position.x(), 10, 1e-5);
  EXPECT_NEAR(m.position.x(), 10, 1e-5);
  EXPECT_NEAR(u.position.z(), m.position.z(), 1e-4);
}

TEST(Strategies, NaiveAndHullCentres) {
  PositioningProblem pb;
  // Square with an interior cluster: centroid is pulled to the cluster, hull centre is not.
  pb.targets = {{0, 0, 0}, {100, 0, 0}, {100, 100, 0}, {0, 100, 0}, {10, 10, 0}, {12, 10, 0}, {10, 12, 0}};
  pb.focal_m.assign(pb.targets.size(), 0.05);
  const auto nu = SolvePositioning(pb, Strategy::kNaiveUniform);
  const auto nh = SolvePositioning(pb, Strategy::kNaiveConvexHull);
  EXPECT_NEAR(nu.position.z(), 55, 1e-12);
  EXPECT_NEAR(nh.position.z(), 55, 1e-12);
  EXPECT_NEAR(nu.position.x(), 232.0 / 7.0, 1e-9);
  EXPECT_LT((nh.position.head<2>() - Vec2(50, 50)).norm(), 1e-9);
  // Triangle: area centroid = vertex mean; a quadrilateral where the vertex mean differs.
  EXPECT_LT((HullCentroid({{0, 0, 0}, {6, 0, 0}, {0, 3, 0}}) - Vec2(2, 1)).norm(), 1e-12);
  // Kite (0,0),(4,0),(4,4),(0,1)... area centroid by hand: split into triangles.
  // T1 (0,0),(4,0),(4,4): area 8, centroid (8/3, 4/3); T2 (0,0),(4,4),(0,1): area 2, centroid (4/3, 5/3).
  EXPECT_LT((HullCentroid({{0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {0, 1, 0}}) - Vec2((8 * 8.0 / 3 + 2 * 4.0 / 3) / 10, (8 * 4.0 / 3 + 2 * 5.0 / 3) / 10)).norm(), 1e-12);
  // Collinear: midpoint of the extremes.
  EXPECT_LT((HullCentroid({{0, 0, 0}, {1, 1, 0}, {4, 4, 0}}) - Vec2(2, 2)).norm(), 1e-12);
}

TEST(Strategies, WeightsPullTowardsTheHeavierTarget) {
  PositioningProblem pb;
  pb.targets = {{-40, 0, 0}, {40, 0, 0}, {0, 30, 0}};
  pb.focal_m = {0.05, 0.05, 0.05};
  const auto base = SolvePositioning(pb, Strategy::kOptUniform);
  pb.weights = {0.6, 0.2, 0.2};
  const auto w = SolvePositioning(pb, Strategy::kOptUniform);
  EXPECT_LT(w.position.x(), base.position.x() - 1.0);
  const auto wm = SolvePositioning(pb, Strategy::kOptMinMax);
  pb.weights.clear();
  const auto bm = SolvePositioning(pb, Strategy::kOptMinMax);
  EXPECT_LT(wm.position.x(), bm.position.x() - 1.0);
}

TEST(Strategies, LongerFocalLengthAllowsLongerRange) {
  // Target 1 has a 20 mm camera: the optimum moves towards it (optical range, not distance).
  PositioningProblem pb;
  pb.targets = {{-40, 0, 0}, {40, 0, 0}};
  pb.focal_m = {0.05, 0.02};
  pb.r_lim = 1.66e-4;
  const auto r = SolvePositioning(pb, Strategy::kOptUniform);
  EXPECT_GT(r.position.x(), 1.0);
}

TEST(Strategies, WarmStartGivesSameOptimum) {
  PositioningProblem pb = FourSymmetric();
  pb.targets[0].x() = 70;
  SolveOptions o;
  o.initial_guess = Vec3(-40, 30, 95);
  for (Strategy s : {Strategy::kOptUniform, Strategy::kOptMinMax}) {
    const auto cold = SolvePositioning(pb, s);
    const auto warm = SolvePositioning(pb, s, o);
    EXPECT_LT(Rel(warm.index, cold.index), 1e-8) << StrategyName(s);
  }
  o.initial_guess = Vec3(kNaN, 0, 0);
  EXPECT_EQ(SolvePositioning(pb, Strategy::kOptUniform, o).status, ErrorCode::kInvalidInput);
}

TEST(Strategies, Names) {
  Strategy s;
  for (Strategy c : {Strategy::kNaiveUniform, Strategy::kNaiveConvexHull, Strategy::kAnalytic,
                     Strategy::kOptUniform, Strategy::kOptMinMax}) {
    ASSERT_TRUE(ParseStrategy(StrategyName(c), &s));
    EXPECT_EQ(s, c);
  }
  EXPECT_FALSE(ParseStrategy("greedy", &s));
}

}  // namespace
}  // namespace swarmtrack::chameleon
