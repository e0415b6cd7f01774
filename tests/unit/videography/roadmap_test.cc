#include "swarmtrack/videography/roadmap.h"

#include <gtest/gtest.h>
#include <ompl/util/RandomNumbers.h>

#include <Eigen/Dense>
#include <cmath>

#include "swarmtrack/core/random.h"
#include "swarmtrack/test_support/result.h"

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

// The roadmap built, or null with the error reported.
std::unique_ptr<Roadmap> Built(core::Result<std::unique_ptr<Roadmap>> r) {
  EXPECT_TRUE(test::Ok(r));
  return r.ok() ? std::move(r).value() : nullptr;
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
    const auto map = Built(Roadmap::Build(obs, params));
    ASSERT_NE(map, nullptr);
    EXPECT_GE(map->milestones(), 300u);
    for (int q = 0; q < 10; ++q) {
      Vec3 a, b;
      do {
        a = Vec3(rng.Uniform(-9, 9), rng.Uniform(-9, 9), rng.Uniform(0.6, 4.9));
      } while (!map->IsClear(a));
      do {
        b = Vec3(rng.Uniform(-9, 9), rng.Uniform(-9, 9), rng.Uniform(0.6, 4.9));
      } while (!map->IsClear(b));
      const auto found_path = map->Path(a, b);
      if (!found_path) {
        ADD_FAILURE() << "seed " << seed << " scene " << scene << " query " << q << ": " << found_path.error().message;
        continue;
      }
      const std::vector<Vec3>& path = *found_path;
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
  const auto map = Built(Roadmap::Build(obs, Volume()));
  ASSERT_NE(map, nullptr);
  // Either side of the left obstacle at its mid-height: the straight segment runs through it.
  const Vec3 a(-8, 0, 2), b(-1, 0, 2);
  ASSERT_TRUE(obs[0].SegmentIntersects(a, b));
  const auto found = map->Path(a, b);
  ASSERT_TRUE(test::Ok(found));
  const std::vector<Vec3>& path = *found;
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
  const auto first = Built(Roadmap::Build(obs, Volume()));
  ASSERT_NE(first, nullptr);
  // Other OMPL random numbers drawn in between move OMPL's process-wide seed sequence (which a
  // roadmap seeded only by ompl::RNG::setSeed would follow); ours has its own seed.
  for (int i = 0; i < 5; ++i) {
    ompl::RNG other;
    (void)other.uniform01();
  }
  const auto second = Built(Roadmap::Build(obs, Volume()));
  ASSERT_NE(second, nullptr);
  ASSERT_EQ(first->milestones(), second->milestones());
  EXPECT_EQ(first->edges(), second->edges());
  const auto m1 = first->MilestonePositions(), m2 = second->MilestonePositions();
  for (std::size_t i = 0; i < m1.size(); ++i) ASSERT_EQ(m1[i], m2[i]) << "milestone " << i;
  const auto found1 = first->Path(Vec3(-8, 0, 2), Vec3(8, 1, 2.5));
  const auto found2 = second->Path(Vec3(-8, 0, 2), Vec3(8, 1, 2.5));
  ASSERT_TRUE(test::Ok(found1));
  ASSERT_TRUE(test::Ok(found2));
  const std::vector<Vec3>&p1 = *found1, &p2 = *found2;
  ASSERT_EQ(p1.size(), p2.size());
  for (std::size_t i = 0; i < p1.size(); ++i) EXPECT_EQ(p1[i], p2[i]) << "waypoint " << i;

  RoadmapParams other = Volume();
  other.seed = 8;
  const auto third = Built(Roadmap::Build(obs, other));
  ASSERT_NE(third, nullptr);
  EXPECT_NE(third->MilestonePositions().front(), m1.front()) << "another seed, another roadmap";
}

TEST(Roadmap, AnUnreachableEndIsAClearError) {
  const std::vector<Ellipsoid> obs = PaperObstacles();
  const auto map = Built(Roadmap::Build(obs, Volume()));
  ASSERT_NE(map, nullptr);
  const auto centre = map->Path(Vec3(0, 5, 2), Vec3(-4.4, 0, 2));  // the goal at the centre
  ASSERT_FALSE(centre.ok());
  EXPECT_EQ(centre.error().source, "videography");
  EXPECT_EQ(centre.error().code, static_cast<int>(ErrorCode::kNoPath));
  std::string why = centre.error().message;
  EXPECT_NE(why.find("goal"), std::string::npos) << why;
  EXPECT_NE(why.find("inside obstacles[0]"), std::string::npos) << why;
  why = test::Why(map->Path(Vec3(4.4, 0, 4.2), Vec3(0, 5, 2)));  // 0.2 m above the right one
  EXPECT_NE(why.find("start"), std::string::npos) << why;
  EXPECT_NE(why.find("within the clearance 0.5 m"), std::string::npos) << why;
  EXPECT_NE(why.find("obstacles[1]"), std::string::npos) << why;
  why = test::Why(map->Path(Vec3(0, kNaN, 2), Vec3(0, 5, 2)));
  EXPECT_NE(why.find("finite"), std::string::npos) << why;
  // A goal sealed off: a shell of obstacles around it leaves it clear but unreachable.
  std::vector<Ellipsoid> box;
  for (int s : {-1, 1}) {
    box.push_back(Ellipsoid::FromYaw(Vec3(5 + 1.6 * s, 5, 2.5), Vec3(0.5, 3, 3), 0));
    box.push_back(Ellipsoid::FromYaw(Vec3(5, 5 + 1.6 * s, 2.5), Vec3(3, 0.5, 3), 0));
  }
  const auto sealed = Built(Roadmap::Build(box, Volume()));
  ASSERT_NE(sealed, nullptr);
  const Vec3 inside(5, 5, 2.5);
  ASSERT_TRUE(sealed->IsClear(inside));
  why = test::Why(sealed->Path(Vec3(-5, -5, 2), inside));
  EXPECT_NE(why.find("goal"), std::string::npos) << why;
}

TEST(Roadmap, ExitLeavesTheClearanceStraightAway) {
  const std::vector<Ellipsoid> obs = PaperObstacles();
  const auto map = Built(Roadmap::Build(obs, Volume()));
  ASSERT_NE(map, nullptr);
  const Vec3 clear(0, 5, 2);
  const auto same = map->Exit(clear);
  ASSERT_TRUE(test::Ok(same));
  EXPECT_EQ(*same, clear);
  const Vec3 close(-4.4, 1.2, 2.0);  // 0.2 m beside the left obstacle
  ASSERT_FALSE(map->IsClear(close));
  const auto left = map->Exit(close);
  ASSERT_TRUE(test::Ok(left));
  Vec3 out = *left;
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
    const auto way_out = map->Exit(chord);
    ASSERT_TRUE(test::Ok(way_out));
    out = *way_out;
    EXPECT_TRUE(map->IsClear(out));
    EXPECT_NEAR(out.y(), 0.0, 1e-12);
    EXPECT_GT(out.x(), -4.4 + 1.4 + 0.5);
  }
  const std::string why = test::Why(map->Exit(Vec3(-4.4, 0, 2)));
  EXPECT_NE(why.find("centre of obstacles[0]"), std::string::npos) << why;
}

TEST(Roadmap, BadParametersAreNamed) {
  RoadmapParams p = Volume();
  p.upper.z() = 0.0;
  const auto flat = Roadmap::Build({}, p);
  ASSERT_FALSE(flat.ok());
  EXPECT_EQ(flat.error().code, static_cast<int>(ErrorCode::kInvalidInput));
  EXPECT_NE(test::Why(flat).find("upper"), std::string::npos) << test::Why(flat);
  p = Volume();
  p.milestones = 1;
  EXPECT_NE(test::Why(Roadmap::Build({}, p)).find("milestones"), std::string::npos);
  p = Volume();
  p.check_step_m = 0.0;
  EXPECT_NE(test::Why(Roadmap::Build({}, p)).find("check_step_m"), std::string::npos);
  Ellipsoid bad;
  bad.semi_axes.x() = -1;
  EXPECT_NE(test::Why(Roadmap::Build({bad}, Volume())).find("obstacles[0].semi_axes"), std::string::npos);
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

// OMPL's 3-D state space makes a random linear projection (an Eigen::MatrixXd) whose storage
// OMPL frees itself. This binary copies a MatrixXd too, so it exports its own copy of Eigen's
// assignment, which OMPL's projection then calls: under ASan without EIGEN_MALLOC_ALREADY_ALIGNED
// (CMakeLists.txt) that copy allocated with Eigen's offset and OMPL's free() stopped the process.
TEST(Roadmap, BuildsBesideThisBinarysOwnEigenAllocations) {
  const Eigen::MatrixXd a = Eigen::MatrixXd::Identity(3, 2);
  Eigen::MatrixXd b;
  b = a;
  EXPECT_EQ(b, a);
  const auto map = Built(Roadmap::Build(PaperObstacles(), Volume()));
  ASSERT_NE(map, nullptr);
  EXPECT_GT(map->milestones(), 0u);
}

}  // namespace
}  // namespace swarmtrack::videography
