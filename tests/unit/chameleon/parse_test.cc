#include "swarmtrack/chameleon/parse.h"

#include <gtest/gtest.h>

namespace swarmtrack::chameleon {
namespace {

/// The error message of a failed parse ("" when it succeeded).
template <typename T>
std::string Why(const core::Result<T>& r) {
  return r.ok() ? std::string() : r.error().message;
}

TEST(Parse, Targets) {
  const auto t = ParseTargets("50,0,0; -50, 0,0;0,50,0 ;0,-5e1,0");
  ASSERT_TRUE(t.ok()) << Why(t);
  ASSERT_EQ(t->size(), 4u);
  EXPECT_EQ((*t)[1], Vec3(-50, 0, 0));
  EXPECT_EQ((*t)[3], Vec3(0, -50, 0));
  EXPECT_NE(Why(ParseTargets("1,2,3;4,5")).find("target 2"), std::string::npos) << Why(ParseTargets("1,2,3;4,5"));
  EXPECT_NE(Why(ParseTargets("1,2,x")).find("coordinate 3"), std::string::npos);
  for (const char* bad : {"1,2,nan", "1,2,3;;4,5,6", "", "1,2,3,4", "1,2,1e999"}) {
    const auto r = ParseTargets(bad);
    EXPECT_FALSE(r.ok()) << "'" << bad << "'";
    if (!r.ok()) {
      EXPECT_EQ(CodeOf(core::Status(r.error())), ErrorCode::kInvalidInput);
      EXPECT_EQ(r.error().source, kErrorSource);
    }
  }
}

TEST(Parse, Lists) {
  const auto v = ParseDoubleList("50, 20,50,50");
  ASSERT_TRUE(v.ok()) << Why(v);
  EXPECT_EQ(v.value(), (std::vector<double>{50, 20, 50, 50}));
  EXPECT_NE(Why(ParseDoubleList("50,,20")).find("entry 2"), std::string::npos);
  EXPECT_FALSE(ParseDoubleList("50mm").ok());
  double d = 0;
  EXPECT_TRUE(ParseDouble(" 3.5 ", &d));
  EXPECT_DOUBLE_EQ(d, 3.5);
  EXPECT_FALSE(ParseDouble("inf", &d));
}

}  // namespace
}  // namespace swarmtrack::chameleon
