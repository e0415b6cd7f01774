#pragma once
/// Error codes of the chameleon library. Geometry and solvers report failure through the
/// libraries' one core::Status (source "chameleon", code = an ErrorCode, a message saying what
/// failed) instead of throwing, so that a control loop can keep its previous reference. Solver
/// results that are always returned with a value (PositioningResult, AssignmentResult) carry the
/// code of how they ended in a `status` field (kNotConverged: stopped on the iteration limit, the
/// value is usable).

#include <cstdint>
#include <string>
#include <string_view>

#include "swarmtrack/core/result.h"

namespace swarmtrack::chameleon {

enum class ErrorCode : std::int32_t {
  kOk = 0,                 ///< no error (the code of an ok core::Status)
  kInvalidInput,           ///< a configuration failed IsValid(); the message names the field
  kGimbalLock,             ///< the middle (roll) joint is at +-pi/2: yaw and pitch are not separable
  kNoGroundIntersection,   ///< the line of sight does not reach the ground plane below the camera
  kBehindCamera,           ///< the point is not in front of the image plane (z_c <= 0)
  kNumericalFailure,       ///< the solver produced a non-finite value or failed
  kNotConverged,           ///< the solver stopped on its iteration limit; the result is usable
};

/// core::Error::source of the chameleon library's errors.
inline constexpr std::string_view kErrorSource = "chameleon";

/// Stable lower-case name, e.g. "gimbal_lock".
std::string_view ErrorCodeName(ErrorCode c);

/// A failed Status with code `c` and `message` (default: the code's name).
core::Status Fail(ErrorCode c, std::string message = {});

/// The Error of Fail(c, message), for a Result<T>.
core::Error MakeError(ErrorCode c, std::string message);

/// The code of a Status: kOk when ok, the chameleon code of a chameleon error, else kInvalidInput.
ErrorCode CodeOf(const core::Status& s);

/// `status == ErrorCode::kGimbalLock`: compares the code (kOk: the status is ok).
inline bool operator==(const core::Status& s, ErrorCode c) { return CodeOf(s) == c; }

/// Stable lower-case name of a status' code ("ok" when ok).
inline std::string_view StatusName(const core::Status& s) { return ErrorCodeName(CodeOf(s)); }
inline std::string_view StatusName(ErrorCode c) { return ErrorCodeName(c); }

}  // namespace swarmtrack::chameleon
