#include "swarmtrack/chameleon/status.h"

namespace swarmtrack::chameleon {

std::string_view StatusName(Status s) {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kInvalidInput: return "invalid_input";
    case Status::kGimbalLock: return "gimbal_lock";
    case Status::kNoGroundIntersection: return "no_ground_intersection";
    case Status::kBehindCamera: return "behind_camera";
    case Status::kNumericalFailure: return "numerical_failure";
    case Status::kNotConverged: return "not_converged";
  }
  return "unknown";
}

}  // namespace swarmtrack::chameleon
