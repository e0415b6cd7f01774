#pragma once
/// Error and result types of the transport boundary: nothing throws across the interface; every
/// vendor error (Fast DDS ReturnCode_t / nullptr, Cyclone dds_return_t) becomes one error, the
/// libraries' one core::Error (source = the vendor's name, operation, code = the vendor's return
/// code, message). transport::Result / Status are core::Result / Status.

#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include "swarmtrack/core/result.h"

namespace swarmtrack::transport {

/// Which implementation of the transport.
enum class Vendor : std::uint8_t {
  kInProcess = 0,   ///< in-process bus (unit tests, the single-process simulator)
  kFastDds = 1,     ///< eProsima Fast DDS 2.9 (C++ API)
  kCycloneDds = 2,  ///< Eclipse Cyclone DDS 0.10 (C API)
};

const char* ToString(Vendor vendor);
/// Parses "fastdds" | "cyclonedds" | "inprocess" (also "fast-dds", "cyclone"); nullopt if unknown.
std::optional<Vendor> ParseVendor(const std::string& text);

/// One error type for every vendor (and every library): source = ToString(vendor), operation =
/// what was attempted (e.g. "create_participant", "take Consensus"), code = the vendor return code
/// or -1, message = detail. ToString(): "fastdds: create_participant failed (code -1): detail".
using TransportError = core::Error;

/// Value or error.
template <typename T>
using Result = core::Result<T>;

/// Success or error.
using Status = core::Status;

inline TransportError MakeError(Vendor vendor, std::string operation, std::int32_t code,
                                std::string message) {
  return core::MakeError(ToString(vendor), std::move(operation), code, std::move(message));
}

}  // namespace swarmtrack::transport
