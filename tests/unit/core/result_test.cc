// core::Result / core::Status / core::Error (core/result.h): the one result type of the libraries.

#include "swarmtrack/core/result.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

namespace swarmtrack::core {
namespace {

Result<int> Half(int v) {
  if (v % 2 != 0) return MakeError("scenario", "", 3, "odd value " + std::to_string(v));
  return v / 2;
}

TEST(Result, ValueOrErrorWithCodeAndMessage) {
  const auto ok = Half(8);
  ASSERT_TRUE(ok.ok());
  EXPECT_TRUE(static_cast<bool>(ok));
  EXPECT_EQ(ok.value(), 4);
  EXPECT_EQ(*ok, 4);
  const auto bad = Half(7);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, 3);
  EXPECT_EQ(bad.error().source, "scenario");
  EXPECT_EQ(bad.error().message, "odd value 7");
  EXPECT_EQ(bad.error().ToString(), "scenario: odd value 7");
  // Move-only values, taken out by value (safe in a range-for over a temporary).
  Result<std::unique_ptr<int>> p = std::make_unique<int>(5);
  ASSERT_TRUE(p.ok());
  const std::unique_ptr<int> taken = std::move(p).value();
  EXPECT_EQ(*taken, 5);
  int sum = 0;
  for (int v : Result<std::vector<int>>(std::vector<int>{1, 2, 3}).value()) sum += v;
  EXPECT_EQ(sum, 6);
}

TEST(Status, OkOrError) {
  EXPECT_TRUE(Status::Ok().ok());
  EXPECT_TRUE(Status().ok());
  const Status s = MakeError("fastdds", "create_participant", -1, "no interface");
  EXPECT_FALSE(s.ok());
  EXPECT_FALSE(static_cast<bool>(s));
  // The transport's wording, kept for every error with an operation.
  EXPECT_EQ(s.error().ToString(), "fastdds: create_participant failed (code -1): no interface");
  EXPECT_EQ(MakeError("cyclonedds", "take Consensus", 7, "").ToString(), "cyclonedds: take Consensus failed (code 7)");
  EXPECT_EQ(MakeError("just a message").ToString(), "just a message");
  EXPECT_EQ(MakeError("just a message").code, -1);
}

// A loader reports every problem of a file in one Error, one per line.
TEST(Error, SeveralProblemsOnePerLine) {
  const Error e = MakeError("scenario", "", 4, JoinLines({"a.toml:1:1: first", "a.toml:2:1: second"}));
  EXPECT_EQ(e.message, "a.toml:1:1: first\na.toml:2:1: second");
  EXPECT_EQ(e.Lines(), (std::vector<std::string>{"a.toml:1:1: first", "a.toml:2:1: second"}));
  EXPECT_EQ(MakeError("one").Lines(), std::vector<std::string>{"one"});
  EXPECT_TRUE(MakeError("").Lines().empty());
  EXPECT_EQ(MakeError("x\n").Lines(), std::vector<std::string>{"x"});
  EXPECT_EQ(MakeError("x\n\ny").Lines(), (std::vector<std::string>{"x", "", "y"}));
  EXPECT_EQ(JoinLines({}), "");
}

}  // namespace
}  // namespace swarmtrack::core
