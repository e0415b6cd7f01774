#pragma once
/// Error codes of the recording library: the MCAP writer and reader, the sinks, the recorders,
/// the Protobuf conversions and the reports from a recording return core::Result / core::Status
/// (source "recording", code = an ErrorCode, the message naming the file, record or field).

#include <cstdint>
#include <string>
#include <string_view>

#include "swarmtrack/core/result.h"

namespace swarmtrack::recording {

enum class ErrorCode : std::int32_t {
  kOk = 0,           ///< no error
  kIo = 1,           ///< a file that cannot be opened, read, written or closed
  kUsage = 2,        ///< a call out of turn (not open, already open), an unknown id, bad options, too many
  kCorrupt = 3,      ///< not an MCAP file, or a damaged one (a CRC mismatch, a record past its end)
  kUndecodable = 4,  ///< a message that cannot be the packet it stands for, or the reverse
  kIncomplete = 5,   ///< a recording without what its report needs (a channel, a start record, a step)
};

/// core::Error::source of the recording library's errors.
inline constexpr std::string_view kErrorSource = "recording";

/// An error of this library with code `c`.
inline core::Error MakeError(ErrorCode c, std::string message) {
  return core::MakeError(std::string(kErrorSource), {}, static_cast<std::int32_t>(c), std::move(message));
}

}  // namespace swarmtrack::recording
