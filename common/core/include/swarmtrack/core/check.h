#pragma once
/// Always-on checks for programmer errors (violated preconditions, impossible states). They abort
/// with the location and message in every build type; bad *input* is reported through IsValid()
/// and status values instead, never through these.

#include <cstdio>
#include <cstdlib>
#include <string>

namespace swarmtrack::internal {
[[noreturn]] inline void CheckFailed(const char* file, int line, const char* condition, const std::string& message) {
  std::fprintf(stderr, "%s:%d: check failed: %s: %s\n", file, line, condition, message.c_str());
  std::fflush(stderr);
  std::abort();
}
}  // namespace swarmtrack::internal

#define SWARMTRACK_CHECK(condition, message)                                            \
  do {                                                                                  \
    if (!(condition)) ::swarmtrack::internal::CheckFailed(__FILE__, __LINE__, #condition, (message)); \
  } while (false)
