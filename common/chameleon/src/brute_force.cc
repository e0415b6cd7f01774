#include <algorithm>
#include <cmath>
#include <limits>

#include "swarmtrack/chameleon/camera.h"
#include "swarmtrack/chameleon/positioning.h"
#include "swarmtrack/core/random.h"

namespace swarmtrack::chameleon {

Vec3 BruteForceMinimum(const PositioningProblem& pb, bool minmax, int grid, int levels) {
  grid = std::max(grid, 5);
  Vec3 lo(std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(), pb.h_min);
  Vec3 hi(-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(), pb.h_max);
  for (const auto& t : pb.targets) {
    lo.head<2>() = lo.head<2>().cwiseMin(t.head<2>());
    hi.head<2>() = hi.head<2>().cwiseMax(t.head<2>());
  }
  const Vec3 lo0 = lo, hi0 = hi;
  Vec3 best = 0.5 * (lo + hi);
  double best_j = std::numeric_limits<double>::infinity();
  const double steps = static_cast<double>(grid - 1);
  for (int level = 0; level < levels; ++level) {
    const Vec3 step = (hi - lo) / steps;
    for (int i = 0; i < grid; ++i) {
      for (int j = 0; j < grid; ++j) {
        for (int k = 0; k < grid; ++k) {
          const Vec3 p = lo + Vec3(i * step.x(), j * step.y(), k * step.z());
          const double v = minmax ? MinMaxIndex(pb, p) : UniformIndex(pb, p);
          if (v < best_j) {
            best_j = v;
            best = p;
          }
        }
      }
    }
    // Halve the box around the best node. A convex index keeps its minimiser near the best node
    // unless the level sets are very elongated (the min-max ridges); halving instead of zooming
    // to a few cells leaves a wide margin for those.
    const Vec3 half = 0.25 * (hi - lo);
    lo = (best - half).cwiseMax(lo0);
    hi = (best + half).cwiseMin(hi0);
    if ((hi - lo).maxCoeff() < 1e-10) break;
  }
  // The zoom alone can stop next to, not on, a min-max ridge: a grid node just off the ridge
  // but further along it may beat the nodes around the minimiser. Finish with a pattern search
  // over the 26 directions of a 3x3x3 stencil, randomly rotated at every step (fixed seed), which
  // keeps finding the narrow descent wedge along a ridge; the step halves when nothing improves.
  std::vector<Vec3> stencil;
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      for (int k = -1; k <= 1; ++k)
        if (i != 0 || j != 0 || k != 0) stencil.push_back(Vec3(i, j, k).normalized());
  Rng rng(0x5eedULL);
  double step = std::max(1e-3, 0.1 * (hi0 - lo0).maxCoeff() / steps);
  int failures = 0;
  for (int it = 0; it < 200000 && step > 1e-11; ++it) {
    const Mat3 rot = RotZ(rng.Uniform(0, 2 * kPi)) * RotY(rng.Uniform(0, 2 * kPi)) * RotX(rng.Uniform(0, 2 * kPi));
    bool improved = false;
    for (const Vec3& d : stencil) {
      Vec3 p = best + step * (rot * d);
      p.z() = std::clamp(p.z(), pb.h_min, pb.h_max);
      const double v = minmax ? MinMaxIndex(pb, p) : UniformIndex(pb, p);
      if (v < best_j) {
        best_j = v;
        best = p;
        improved = true;
      }
    }
    if (improved) {
      failures = 0;
    } else if (++failures >= 64) {  // many rotations before concluding the step is too long
      step *= 0.5;
      failures = 0;
    }
  }
  return best;
}

}  // namespace swarmtrack::chameleon
