#pragma once
/// Error codes of the videography library. Its loaders and planners return core::Result /
/// core::Status (source "videography", code = an ErrorCode, the message saying what failed; a
/// scenario's every problem, one per line, see core::Error::Lines()).

#include <cstdint>
#include <string>
#include <string_view>

#include "swarmtrack/core/result.h"

namespace swarmtrack::videography {

enum class ErrorCode : std::int32_t {
  kOk = 0,               ///< no error
  kCannotRead = 1,       ///< a scenario file that cannot be opened
  kInvalidScenario = 2,  ///< a scenario that is not TOML, has a field wrong or a --set that does not apply
  kPlanFailed = 3,       ///< the planner cannot build or solve the instance (a shot window off the trajectories)
  kNoPath = 4,           ///< no way on the roadmap (an end within an obstacle's clearance, unconnected parts)
  kMalformed = 5,        ///< a text that is not what it claims to be (a trial summary)
  kInvalidInput = 6,     ///< parameters that fail their IsValid(), a plan without an assignment
  kDoesNotFit = 7,       ///< a plan or prediction too large for its message, a message for another scenario
};

/// core::Error::source of the videography library's errors.
inline constexpr std::string_view kErrorSource = "videography";

/// An error of this library with code `c`.
inline core::Error MakeError(ErrorCode c, std::string message) {
  return core::MakeError(std::string(kErrorSource), {}, static_cast<std::int32_t>(c), std::move(message));
}

}  // namespace swarmtrack::videography
