#pragma once
/// Reference paths between shots (§IV: "a reference path ... computed with a probabilistic
/// roadmap"): a PRM* roadmap (OMPL) over the flight volume with the ellipsoidal obstacles grown by
/// the clearance margin as its validity checker, and shortest collision-free paths on it.
///
/// Determinism (the distributed lockstep run must equal the in-process run byte for byte, and each
/// drone process builds its own roadmap): OMPL's global seed (ompl::RNG::setSeed) only fixes the
/// sequence of seeds handed to RNGs in the order they are created, so two roadmaps built one after
/// the other in one process differ (measured: the same process, setSeed(42), two builds give two
/// roadmaps; `Roadmap.RepeatableWithTheSameSeed`). Instead the sampler's RNG gets a local seed
/// (RNG::setLocalSeed), the roadmap is grown single-threaded to a fixed number of milestones
/// (PRM::growRoadmap with a count, never OMPL's threaded, timed solve()), neighbours come from a
/// brute-force (exact, order-stable) nearest-neighbour structure, and the query (connect the ends,
/// Dijkstra, shortcut) is our own deterministic code. The roadmap is then a function of the
/// obstacles, the parameters and the seed only.
///
/// Clearance: a point is valid when its exact Euclidean distance to every solid ellipsoid is at
/// least margin + step / 2; motions are checked every `check_step_m` (at most), so every point of a
/// checked segment is within step / 2 of a checked point and (the distance being 1-Lipschitz) at
/// least `margin` from every obstacle: the margin holds on the whole segment, not only at samples.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "swarmtrack/core/result.h"
#include "swarmtrack/videography/ellipsoid.h"
#include "swarmtrack/videography/error.h"

namespace swarmtrack::videography {

struct RoadmapParams {
  Vec3 lower = Vec3(-10, -10, 0.5);  ///< flight volume the milestones are drawn from, W, m
  Vec3 upper = Vec3(10, 10, 5.0);    ///< W, m; each > lower
  double clearance_m = 0.5;          ///< distance kept from every ellipsoid, m, in [0, 100]
  double check_step_m = 0.05;        ///< motion-check resolution, m, in (0, 1]
  int milestones = 300;              ///< roadmap size, in [2, 100000]
  std::uint32_t seed = 1;            ///< the sampler's local seed (0 is taken as 1 by OMPL: use >= 1)
  /// False with the offending field named.
  bool IsValid(std::string* why) const;
};

class Roadmap {
 public:
  /// Builds the roadmap (milestones drawn in the volume, each joined to its PRM* neighbours by
  /// valid straight motions). An error (ErrorCode::kInvalidInput) naming the field for bad
  /// parameters or obstacles.
  static core::Result<std::unique_ptr<Roadmap>> Build(const std::vector<Ellipsoid>& obstacles,
                                                      const RoadmapParams& params);
  ~Roadmap();
  Roadmap(const Roadmap&) = delete;
  Roadmap& operator=(const Roadmap&) = delete;

  const RoadmapParams& params() const { return params_; }
  std::size_t milestones() const;
  std::size_t edges() const;
  /// Every milestone, in roadmap order (for plots and tests).
  std::vector<Vec3> MilestonePositions() const;

  /// At least margin + step / 2 from every obstacle (the roadmap's validity).
  bool IsClear(const Vec3& p) const;
  /// The straight motion a -> b checked every check_step_m (both ends included).
  bool SegmentClear(const Vec3& a, const Vec3& b) const;

  /// The shortest path on the roadmap from `a` to `b` (exactly the first and the last point),
  /// shortcut greedily (each point joined to the farthest later one it sees). A straight segment
  /// when a sees b. An error (ErrorCode::kNoPath) saying why: an end that is not clear ("the goal
  /// (x, y, z) is 0.2 m from obstacles[1], within the clearance 0.5 m"), an end that sees no
  /// milestone, or ends in parts of the roadmap that are not connected.
  core::Result<std::vector<Vec3>> Path(const Vec3& a, const Vec3& b) const;

  /// `p` moved straight away from the centre of each obstacle whose clearance it lacks until it
  /// is clear (along such a ray the distance to the convex obstacle only grows): `p` itself when
  /// clear. Points inside an obstacle leave the same way (x̃ interpolated across the edge of an
  /// occlusion lies inside). An error (ErrorCode::kNoPath) when `p` is at an obstacle's centre (no
  /// way out) or the way out meets another obstacle.
  core::Result<Vec3> Exit(const Vec3& p) const;

 private:
  struct Impl;
  Roadmap(const std::vector<Ellipsoid>& obstacles, const RoadmapParams& params);
  RoadmapParams params_;
  std::vector<Ellipsoid> obstacles_;
  std::unique_ptr<Impl> impl_;
};

/// Length of a polyline, m.
double PathLength(const std::vector<Vec3>& path);
/// The point at arc-length fraction f in [0, 1] of a polyline (clamped; a single point is itself).
Vec3 PointAlong(const std::vector<Vec3>& path, double f);

}  // namespace swarmtrack::videography
