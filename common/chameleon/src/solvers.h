#pragma once
// Internal: the iterative strategies, each in its own translation unit so that the Ceres and
// NLopt headers stay out of the rest of the library.

#include "swarmtrack/chameleon/positioning.h"

namespace swarmtrack::chameleon::internal {

/// Eq. (18) on Ceres from start (already inside the altitude bounds).
PositioningResult SolveOptUniform(const PositioningProblem& problem, const Vec3& start,
                                  const SolveOptions& options);

/// Eq. (21) in epigraph form (min t s.t. J_i(p) <= t) on NLopt LD_SLSQP.
PositioningResult SolveOptMinMax(const PositioningProblem& problem, const Vec3& start,
                                 const SolveOptions& options);

/// Gradient of J_i at p (weighted); p must be strictly above target i.
Vec3 TargetIndexGradient(const PositioningProblem& problem, std::size_t i, const Vec3& p);

}  // namespace swarmtrack::chameleon::internal
