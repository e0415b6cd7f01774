#include "swarmtrack/chameleon/parse.h"

#include <gtest/gtest.h>

namespace swarmtrack::chameleon {
namespace {

TEST(Parse, Targets) {
  std::vector<Vec3> t;
  std::string why;
  ASSERT_TRUE(ParseTargets("50,0,0; -50, 0,0;0,50,0 ;0,-5e1,0", &t, &why)) << why;
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(t[1], Vec3(-50, 0, 0));
  EXPECT_EQ(t[3], Vec3(0, -50, 0));
  EXPECT_FALSE(ParseTargets("1,2,3;4,5", &t, &why));
  EXPECT_NE(why.find("target 2"), std::string::npos) << why;
  EXPECT_FALSE(ParseTargets("1,2,x", &t, &why));
  EXPECT_NE(why.find("coordinate 3"), std::string::npos) << why;
  EXPECT_FALSE(ParseTargets("1,2,nan", &t, &why));
  EXPECT_FALSE(ParseTargets("1,2,3;;4,5,6", &t, &why));
  EXPECT_FALSE(ParseTargets("", &t, &why));
  EXPECT_FALSE(ParseTargets("1,2,3,4", &t, &why));
  EXPECT_FALSE(ParseTargets("1,2,1e999", &t, &why));
}

TEST(Parse, Lists) {
  std::vector<double> v;
  std::string why;
  ASSERT_TRUE(ParseDoubleList("50, 20,50,50", &v, &why));
  EXPECT_EQ(v, (std::vector<double>{50, 20, 50, 50}));
  EXPECT_FALSE(ParseDoubleList("50,,20", &v, &why));
  EXPECT_NE(why.find("entry 2"), std::string::npos);
  EXPECT_FALSE(ParseDoubleList("50mm", &v, &why));
  double d = 0;
  EXPECT_TRUE(ParseDouble(" 3.5 ", &d));
  EXPECT_DOUBLE_EQ(d, 3.5);
  EXPECT_FALSE(ParseDouble("inf", &d));
}

}  // namespace
}  // namespace swarmtrack::chameleon
