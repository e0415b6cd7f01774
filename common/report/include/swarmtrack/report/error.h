#pragma once
/// Error codes of the report library: its writers return core::Status (source "report", code =
/// an ErrorCode, the message naming the file or the script).

#include <cstdint>
#include <string>
#include <string_view>

#include "swarmtrack/core/result.h"

namespace swarmtrack::report {

enum class ErrorCode : std::int32_t {
  kOk = 0,             ///< no error
  kCannotWrite = 1,    ///< a file or directory that cannot be created or written
  kNoGnuplot = 2,      ///< gnuplot cannot be started (not installed)
  kGnuplotFailed = 3,  ///< gnuplot ran and failed on a script
};

/// core::Error::source of the report library's errors.
inline constexpr std::string_view kErrorSource = "report";

/// An error of this library with code `c`.
inline core::Error MakeError(ErrorCode c, std::string message) {
  return core::MakeError(std::string(kErrorSource), {}, static_cast<std::int32_t>(c), std::move(message));
}

}  // namespace swarmtrack::report
