#pragma once
/// The one way a library reports failure: a value or an Error (code and message), as Result<T>,
/// or success or an Error, as Status. Nothing throws across a library boundary. Used by the
/// transport (transport::Result / transport::Status are these), the chameleon geometry and solvers,
/// the scenario and recording loaders, the planners, the sinks and writers. Each library names its
/// errors with its `source` and an ErrorCode enum of its own (e.g. scenario/error.h,
/// chameleon/status.h) as `code`. A loader that finds several problems in one file reports them in
/// one Error, one per line (Lines()). Configuration validation keeps its predicate style, `bool
/// IsValid(std::string* why)`, which a loader turns into an Error when it fails.

#include <cstdint>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace swarmtrack::core {

/// What failed and why.
struct Error {
  /// Who reports it, lower case ("fastdds", "cyclonedds", "inprocess", "chameleon", "scenario", a
  /// file path); "" = the caller knows.
  std::string source;
  /// What was attempted, e.g. "create_participant", "take Consensus"; "" = none in particular.
  std::string operation;
  /// The source's code: a vendor return code (Fast DDS ReturnCode_t, Cyclone dds_return_t), a
  /// library's error enum as a number (e.g. chameleon::ErrorCode); -1 = unspecified.
  std::int32_t code = -1;
  /// Human-readable detail, naming the field or value at fault.
  std::string message;

  /// "source: operation failed (code N): message" (parts that are empty left out).
  std::string ToString() const {
    std::string s = source;
    if (!operation.empty()) {
      s += (s.empty() ? "" : ": ") + operation + " failed (code " + std::to_string(code) + ")";
      if (!message.empty()) s += ": " + message;
      return s;
    }
    if (!message.empty()) s += (s.empty() ? "" : ": ") + message;
    return s;
  }

  /// The message's lines (none for an empty message): a loader that finds several problems in
  /// one file reports them all, one per line, e.g. to print each with the caller's prefix.
  std::vector<std::string> Lines() const {
    std::vector<std::string> lines;
    std::size_t start = 0;
    while (start < message.size()) {
      std::size_t end = message.find('\n', start);
      if (end == std::string::npos) end = message.size();
      lines.push_back(message.substr(start, end - start));
      start = end + 1;
    }
    return lines;
  }
};

inline Error MakeError(std::string source, std::string operation, std::int32_t code, std::string message) {
  return Error{std::move(source), std::move(operation), code, std::move(message)};
}
/// An error with a message alone (code -1).
inline Error MakeError(std::string message) { return Error{{}, {}, -1, std::move(message)}; }

/// `lines` joined by '\n': one message reporting several problems (Error::Lines() splits it).
inline std::string JoinLines(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += (s.empty() ? "" : "\n") + l;
  return s;
}

/// Value or Error (std::expected is C++23).
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}      // NOLINT(google-explicit-constructor)
  Result(Error error) : v_(std::move(error)) {}  // NOLINT(google-explicit-constructor)

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& value() & { return std::get<0>(v_); }
  const T& value() const& { return std::get<0>(v_); }
  T value() && { return std::get<0>(std::move(v_)); }  // by value: safe in range-for
  T* operator->() { return &std::get<0>(v_); }
  const T* operator->() const { return &std::get<0>(v_); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  const Error& error() const { return std::get<1>(v_); }

 private:
  std::variant<T, Error> v_;
};

/// Success or Error.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)), ok_(false) {}  // NOLINT(google-explicit-constructor)
  static Status Ok() { return {}; }
  bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  const Error& error() const { return error_; }

 private:
  Error error_;
  bool ok_ = true;
};

}  // namespace swarmtrack::core
