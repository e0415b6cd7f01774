#pragma once
/// Error and result types of the transport boundary: nothing throws across the interface; every
/// vendor error (Fast DDS ReturnCode_t / nullptr, Cyclone dds_return_t) becomes one TransportError.

#include <cstdint>
#include <string>
#include <utility>
#include <variant>

namespace swarmtrack::transport {

/// Which implementation of the transport.
enum class Vendor : std::uint8_t {
  kInProcess = 0,   ///< in-process bus (unit tests, the single-process simulator)
  kFastDds = 1,     ///< eProsima Fast DDS 2.9 (C++ API)
  kCycloneDds = 2,  ///< Eclipse Cyclone DDS 0.10 (C API)
};

const char* ToString(Vendor vendor);
/// Parses "fastdds" | "cyclonedds" | "inprocess" (also "fast-dds", "cyclone"); false if unknown.
bool ParseVendor(const std::string& text, Vendor* vendor);

/// One error type for every vendor.
struct TransportError {
  Vendor vendor = Vendor::kInProcess;
  std::string operation;  ///< what was attempted, e.g. "create_participant", "take Consensus"
  std::int32_t code = 0;  ///< vendor return code (Fast DDS ReturnCode_t, Cyclone dds_return_t), or -1
  std::string message;    ///< human-readable detail

  std::string ToString() const;
};

/// Value or TransportError (std::expected is C++23).
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}                 // NOLINT(google-explicit-constructor)
  Result(TransportError error) : v_(std::move(error)) {}    // NOLINT(google-explicit-constructor)

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& value() & { return std::get<0>(v_); }
  const T& value() const& { return std::get<0>(v_); }
  T value() && { return std::get<0>(std::move(v_)); }  // by value: safe in range-for
  T* operator->() { return &std::get<0>(v_); }
  const T* operator->() const { return &std::get<0>(v_); }
  T& operator*() & { return value(); }
  const TransportError& error() const { return std::get<1>(v_); }

 private:
  std::variant<T, TransportError> v_;
};

/// Success or TransportError.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(TransportError error) : error_(std::move(error)), ok_(false) {}  // NOLINT
  static Status Ok() { return {}; }
  bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  const TransportError& error() const { return error_; }

 private:
  TransportError error_;
  bool ok_ = true;
};

inline TransportError MakeError(Vendor vendor, std::string operation, std::int32_t code,
                                std::string message) {
  return TransportError{vendor, std::move(operation), code, std::move(message)};
}

}  // namespace swarmtrack::transport
