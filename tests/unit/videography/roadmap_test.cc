#include "swarmtrack/videography/roadmap.h"

#include <gtest/gtest.h>
#include <ompl/util/RandomNumbers.h>

#include <cmath>

#include "swarmtrack/core/random.h"

namespace swarmtrack::videography {
namespace {

// The smallest distance from the polyline to any obstacle, sampled every 5 mm with the exact
// ellipsoid distance (independent of the roadmap's own checker and of OMPL).
double MinClearance(const std::vector<Vec3>& path, const std::vector<Ellipsoid>& obstacles) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double len = (path[i] - path[i - 1]).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / 0.005)));
    for (int k = 0; k <= n; ++k) {
      const Vec3 p = path[i - 1] + (path[i] - path[i - 1]) * (static_cast<double>(k) / n);
      for (const Ellipsoid& o : obstacles) best = std::min(best, o.DistanceOutside(p));
    }
  }
  return best;
}

RoadmapParams Volume() {
  RoadmapParams p;
  p.lower = Vec3(-10, -10, 0.5);
  p.upper = Vec3(10, 10, 5.0);
  p.clearance_m = 0.5;
  p.milestones = 300;
  p.seed = 7;
  return p;
}

// The paper scenario's two obstacles (scenarios/videography/paper-nine-shots.toml).
std::vector<Ellipsoid> PaperObstacles() {
  return {Ellipsoid::FromYaw(Vec3(-4.4, 0, 2), Vec3(1.4, 1.0, 2.0), 0.0),
          Ellipsoid::FromYaw(Vec3(4.4, 0, 2), Vec3(1.4, 1.0, 2.0), 20.0 * kPi / 180.0)};
}

TEST(Roadmap, PathsClearEveryObstacleByTheMarginOnRandomScenes) {
  const std::uint64_t seed = 20261222;
  Rng rng(seed);
  int found = 0, detours = 0;
  for (int scene = 0; scene < 8; ++scene) {
    std::vector<Ellipsoid> obs;
    for (int i = 0; i < 3; ++i) {
      obs.push_back(Ellipsoid::FromYaw(Vec3(rng.Uniform(-6, 6), rng.Uniform(-6, 6), rng.Uniform(1, 4)),
                                       Vec3(rng.Uniform(0.5, 2.5), rng.Uniform(0.5, 2.5), rng.Uniform(1, 3)),
                                       rng.Uniform(-kPi, kPi)));
    }
    RoadmapParams params = Volume();
    params.seed = static_cast<std::uint32_t>(scene + 1);
    std::string why;
    const auto map = Roadmap::Build(obs, params, &why);
    ASSERT_NE(map, nullptr) << why;
    EXPECT_GE(map->milestones(), 300u);
    for (int q = 0; q < 10; ++q) {
      Vec3 a, b;
      do {
        a = Vec3(rng.Uniform(-9, 9), rng.Uniform(-9, 9), rng.Uniform(0.6, 4.9));
      } while (!map->IsClear(a));
      do {
        b = Vec3(rng.Uniform(-9, 9), rng.Uniform(-9, 9), rng.Uniform(0.6, 4.9));
      } while (!map->IsClear(b));
      std::vector<Vec3> path;
      if (!map->Path(a, b, &path, &why)) {
        ADD_FAILURE() << "seed " << seed << " scene " << scene << " query " << q << ": " << why;
        continue;
      }
      ++found;
      detours += path.size() > 2 ? 1 : 0;
      ASSERT_GE(path.size(), 2u);
      EXPECT_EQ(path.front(), a) << "the start is exact";
      EXPECT_EQ(path.back(), b) << "the goal is exact";
      EXPECT_GE(MinClearance(path, obs), params.clearance_m - 1e-9)
          << "seed " << seed << " scene " << scene << " query " << q;
    }
  }
  EXPECT_EQ(found, 80);
  EXPECT_GT(detours, 5) << "the scenes should make some straight segments collide";
}

TEST(Roadmap, GoesAroundAnObstacleInTheWay) {
  const std::vector<Ellipsoid> obs = PaperObstacles();
  std::string why;
  const auto map = Roadmap::Build(obs, Volume(), &why);
  ASSERT_NE(map, nullptr) << why;
  // Either side of the left obstacle at its mid-height: the straight segment runs through it.
  const Vec3 a(-8, 0, 2), b(-1, 0, 2);
  ASSERT_TRUE(obs[0].SegmentIntersects(a, b));
  std::vector<Vec3> path;
  ASSERT_TRUE(map->Path(a, b, &path, &why)) << why;
  EXPECT_GT(path.size(), 2u);
  EXPECT_GE(MinClearance(path, obs), 0.5 - 1e-9);
  // Around (not over: 4 m tall, the volume ends at 5 m) a 1.4 + 0.5 m half-width: at least the
  // two legs of the triangle through (-4.4, ±1.9 / cos, 2); far from an aimless wander.
  const double straight = (b - a).norm();
  EXPECT_GT(PathLength(path), straight);
  EXPECT_LT(PathLength(path), 1.6 * straight);
}

TEST(Roadmap, RepeatableWithTheSameSeedWhateverOmplDrewBefore) {
  const std::vector<Ellipsoid> obs = PaperObstacles();
  std::string why;
  const auto first = Roadmap::Build(obs, Volume(), &why);
  ASSERT_NE(first, nullptr) << why;
  // Other OMPL random numbers drawn in between move OMPL's process-wide seed sequence (which a
  // roadmap seeded only by ompl::RNG::setSeed would follow); ours has its own seed.
  for (int i = 0; i < 5; ++i) {
    ompl::RNG other;
    (void)other.uniform01();
  }
  const auto second = Roadmap::Build(obs, Volume(), &why);
  ASSERT_NE(second, nullptr) << why;
  ASSERT_EQ(first->milestones(), second->milestones());
  EXPECT_EQ(first->edges(), second->edges());
  const auto m1 = first->MilestonePositions(), m2 = second->MilestonePositions();
  for (std::size_t i = 0; i < m1.size(); ++i) ASSERT_EQ(m1[i], m2[i]) << "milestone " << i;
  std::vector<Vec3> p1, p2;
  ASSERT_TRUE(first->Path(Vec3(-8, 0, 2), Vec3(8, 1, 2.5), &p1, &why)) << why;
  ASSERT_TRUE(second->Path(Vec3(-8, 0, 2), Vec3(8, 1, 2.5), &p2, &why)) << why;
  ASSERT_EQ(p1.size(), p2.size());
  for (std::size_t i = 0; i < p1.size(); ++i) EXPECT_EQ(p1[i], p2[i]) << "waypoint " << i;

  RoadmapParams other = Volume();
  other.seed = 8;
  const auto third = Roadmap::Build(obs, other, &why);
  ASSERT_NE(third, nullptr) << why;
  EXPECT_NE(third->MilestonePositions().front(), m1.front()) << "another seed, another roadmap";
}

TEST(Roadmap, AnUnreachableEndIsAClearError) {
  const std::vector<Ellipsoid> obs = PaperObstacles();
  std::string why;
  const auto map = Roadmap::Build(obs, Volume(), &why);
  ASSERT_NE(map, nullptr) << why;
  std::vector<Vec3> path = {Vec3(1, 2, 3)};
  EXPECT_FALSE(map->Path(Vec3(0, 5, 2), Vec3(-4.4, 0, 2), &path, &why));  // the goal at the centre
  EXPECT_NE(why.find("goal"), std::string::npos) << why;
  EXPECT_NE(why.find("inside obstacles[0]"), std::string::npos) << why;
  EXPECT_EQ(path.size(), 1u) << "the path is left untouched";
  EXPECT_FALSE(map->Path(Vec3(4.4, 0, 4.2), Vec3(0, 5, 2), &path, &why));  // 0.2 m above the right one
  EXPECT_NE(why.find("start"), std::string::npos) << why;
  EXPECT_NE(why.find("within the clearance 0.5 m"), std::string::npos) << why;
  EXPECT_NE(why.find("obstacles[1]"), std::string::npos) << why;
  EXPECT_FALSE(map->Path(Vec3(0, kNaN, 2), Vec3(0, 5, 2), &path, &why));
  EXPECT_NE(why.find("finite"), std::string::npos) << why;
  // A goal sealed off: a shell of obstacles around it leaves it clear but unreachable.
  std::vector<Ellipsoid> box;
  for (int s : {-1, 1}) {
    box.push_back(Ellipsoid::FromYaw(Vec3(5 + 1.6 * s, 5, 2.5), Vec3(0.5, 3, 3), 0));
    box.push_back(Ellipsoid::FromYaw(Vec3(5, 5 + 1.6 * s, 2.5), Vec3(3, 0.5, 3), 0));
  }
  const auto sealed = Roadmap::Build(box, Volume(), &why);
  ASSERT_NE(sealed, nullptr) << why;
  const Vec3 inside(5, 5, 2.5);
  ASSERT_TRUE(sealed->IsClear(inside));
  EXPECT_FALSE(sealed->Path(Vec3(-5, -5, 2), inside, &path, &why));
  EXPECT_NE(why.find("goal"), std::string::npos) << why;
}

TEST(Roadmap, ExitLeavesTheClearanceStraightAway) {
  const std::vector<Ellipsoid> obs = PaperObstacles();
  std::string why;
  const auto map = Roadmap::Build(obs, Volume(), &why);
  ASSERT_NE(map, nullptr) << why;
  const Vec3 clear(0, 5, 2);
  Vec3 out;
  ASSERT_TRUE(map->Exit(clear, &out, &why)) << why;
  EXPECT_EQ(out, clear);
  const Vec3 close(-4.4, 1.2, 2.0);  // 0.2 m beside the left obstacle
  ASSERT_FALSE(map->IsClear(close));
  ASSERT_TRUE(map->Exit(close, &out, &why)) << why;
  EXPECT_TRUE(map->IsClear(out));
  EXPECT_LT((out - close).norm(), 0.5) << "it leaves by the shortest way here (along the axis)";
  // The distance only grows along the way out.
  double last = 0.0;
  for (int k = 0; k <= 100; ++k) {
    const double d = obs[0].DistanceOutside(close + (out - close) * (k / 100.0));
    EXPECT_GE(d, last - 1e-12);
    last = d;
  }
  // Inside (on a chord of the surface) leaves the same way; the centre has no way out.
  for (const double x : {1.39, 0.7}) {
    const Vec3 chord(-4.4 + x, 0.0, 2.0);
    ASSERT_TRUE(map->Exit(chord, &out, &why)) << why;
    EXPECT_TRUE(map->IsClear(out));
    EXPECT_NEAR(out.y(), 0.0, 1e-12);
    EXPECT_GT(out.x(), -4.4 + 1.4 + 0.5);
  }
  EXPECT_FALSE(map->Exit(Vec3(-4.4, 0, 2), &out, &why));
  EXPECT_NE(why.find("centre of obstacles[0]"), std::string::npos) << why;
}

TEST(Roadmap, BadParametersAreNamed) {
  std::string why;
  RoadmapParams p = Volume();
  p.upper.z() = 0.0;
  EXPECT_EQ(Roadmap::Build({}, p, &why), nullptr);
  EXPECT_NE(why.find("upper"), std::string::npos) << why;
  p = Volume();
  p.milestones = 1;
  EXPECT_EQ(Roadmap::Build({}, p, &why), nullptr);
  EXPECT_NE(why.find("milestones"), std::string::npos) << why;
  p = Volume();
  p.check_step_m = 0.0;
  EXPECT_EQ(Roadmap::Build({}, p, &why), nullptr);
  EXPECT_NE(why.find("check_step_m"), std::string::npos) << why;
  Ellipsoid bad;
  bad.semi_axes.x() = -1;
  EXPECT_EQ(Roadmap::Build({bad}, Volume(), &why), nullptr);
  EXPECT_NE(why.find("obstacles[0].semi_axes"), std::string::npos) << why;
}

TEST(Roadmap, PointAlongIsUniformInLength) {
  const std::vector<Vec3> p = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 3, 0)};
  EXPECT_DOUBLE_EQ(PathLength(p), 4.0);
  EXPECT_EQ(PointAlong(p, 0.0), p.front());
  EXPECT_EQ(PointAlong(p, 1.0), p.back());
  EXPECT_TRUE(PointAlong(p, 0.25).isApprox(Vec3(1, 0, 0)));
  EXPECT_TRUE(PointAlong(p, 0.5).isApprox(Vec3(1, 1, 0)));
  EXPECT_EQ(PointAlong(p, 2.0), p.back());
  EXPECT_EQ(PointAlong({Vec3(2, 2, 2)}, 0.3), Vec3(2, 2, 2));
}

}  // namespace
}  // namespace swarmtrack::videography
