#pragma once
/// GoogleTest helpers for core::Result / core::Status: `ASSERT_TRUE(test::Ok(r))` prints the error
/// when it fails; Why(r) / Lines(r) are the message ("" / none when ok), safe on either outcome.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "swarmtrack/core/result.h"

namespace swarmtrack::test {

template <typename R>
::testing::AssertionResult Ok(const R& r) {
  if (r.ok()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << r.error().ToString();
}

template <typename R>
std::string Why(const R& r) {
  return r.ok() ? std::string() : r.error().message;
}

template <typename R>
std::vector<std::string> Lines(const R& r) {
  return r.ok() ? std::vector<std::string>() : r.error().Lines();
}

}  // namespace swarmtrack::test
