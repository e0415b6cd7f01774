#include "swarmtrack/chameleon/status.h"

namespace swarmtrack::chameleon {

std::string_view ErrorCodeName(ErrorCode c) {
  switch (c) {
    case ErrorCode::kOk: return "ok";
    case ErrorCode::kInvalidInput: return "invalid_input";
    case ErrorCode::kGimbalLock: return "gimbal_lock";
    case ErrorCode::kNoGroundIntersection: return "no_ground_intersection";
    case ErrorCode::kBehindCamera: return "behind_camera";
    case ErrorCode::kNumericalFailure: return "numerical_failure";
    case ErrorCode::kNotConverged: return "not_converged";
  }
  return "unknown";
}

core::Error MakeError(ErrorCode c, std::string message) {
  if (message.empty()) message = std::string(ErrorCodeName(c));
  return core::MakeError(std::string(kErrorSource), {}, static_cast<std::int32_t>(c), std::move(message));
}

core::Status Fail(ErrorCode c, std::string message) { return MakeError(c, std::move(message)); }

ErrorCode CodeOf(const core::Status& s) {
  if (s.ok()) return ErrorCode::kOk;
  if (s.error().source != kErrorSource) return ErrorCode::kInvalidInput;
  return static_cast<ErrorCode>(s.error().code);
}

}  // namespace swarmtrack::chameleon
