#pragma once
/// Result codes of the chameleon library. Geometry and solvers report failure through these
/// values instead of throwing, so that a control loop can keep its previous reference.

#include <string_view>

namespace swarmtrack::chameleon {

enum class Status {
  kOk = 0,
  kInvalidInput,           ///< a configuration failed IsValid(); the why string names the field
  kGimbalLock,             ///< the middle (roll) joint is at +-pi/2: yaw and pitch are not separable
  kNoGroundIntersection,   ///< the line of sight does not reach the ground plane below the camera
  kBehindCamera,           ///< the point is not in front of the image plane (z_c <= 0)
  kNumericalFailure,       ///< the solver produced a non-finite value or failed
  kNotConverged,           ///< the solver stopped on its iteration limit; the result is usable
};

/// Stable lower-case name, e.g. "gimbal_lock".
std::string_view StatusName(Status s);

}  // namespace swarmtrack::chameleon
