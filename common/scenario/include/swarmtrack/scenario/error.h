#pragma once
/// Error codes of the scenario library. Its loaders return core::Result<Scenario> (source
/// "scenario", code = an ErrorCode); the message lists every problem of the file, one per line
/// ("FILE:LINE:COL: field 'a.b': reason", or "--set a.b=...: ..."), see core::Error::Lines().

#include <cstdint>
#include <string>
#include <string_view>

#include "swarmtrack/core/result.h"

namespace swarmtrack::scenario {

enum class ErrorCode : std::int32_t {
  kOk = 0,           ///< no error
  kCannotRead = 1,   ///< the file cannot be opened (missing, a directory, no permission)
  kSyntax = 2,       ///< not TOML (the message has the line and column)
  kIncomplete = 3,   ///< a file without the fields every scenario file sets (empty, truncated)
  kInvalid = 4,      ///< a field of the wrong type, out of range, unknown or inconsistent; a --set that fails
  kBadOverride = 5,  ///< a --set that is not key=value
};

/// core::Error::source of the scenario library's errors.
inline constexpr std::string_view kErrorSource = "scenario";

/// An error of this library with code `c`.
inline core::Error MakeError(ErrorCode c, std::string message) {
  return core::MakeError(std::string(kErrorSource), {}, static_cast<std::int32_t>(c), std::move(message));
}

}  // namespace swarmtrack::scenario
