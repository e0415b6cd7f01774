// protocol::IsValid(ObservationPacket): a camera without a gimbal must give its heading (and its
// bearing when it sees the target); a gimballed (chameleon) camera gives all three joints and may
// leave heading and bearing NaN; every field is held to its one bound of protocol/bounds.h.

#include <gtest/gtest.h>

#include "swarmtrack/protocol/bounds.h"
#include "swarmtrack/protocol/packets.h"

namespace swarmtrack::protocol {
namespace {

ObservationPacket BearingOnly() {
  ObservationPacket p;
  p.header = {3, 1, 0};
  p.target_visible = true;
  p.bearing_rad = 0.2;
  p.yaw_rad = -1.0;
  p.gps_position = Vec3(10, 20, 30);
  return p;
}

ObservationPacket Gimballed() {
  ObservationPacket p;
  p.header = {7, 1, 0};
  p.target_visible = true;
  p.gps_position = Vec3(10, 20, 30);
  p.gimbal_yaw_rad = 2.5;
  p.gimbal_roll_rad = -0.3;
  p.gimbal_pitch_rad = 0.7;
  return p;
}

std::string Why(const ObservationPacket& p) {
  std::string why;
  return IsValid(p, &why) ? "" : why;
}

TEST(ObservationValidation, BearingOnlyNeedsHeadingAndBearing) {
  EXPECT_EQ(Why(BearingOnly()), "");
  EXPECT_FALSE(BearingOnly().HasGimbal());
  auto p = BearingOnly();
  p.yaw_rad = kNaN;
  EXPECT_NE(Why(p).find("yaw_rad"), std::string::npos) << Why(p);
  p = BearingOnly();
  p.bearing_rad = kNaN;
  EXPECT_NE(Why(p).find("bearing_rad"), std::string::npos) << Why(p);
  EXPECT_NE(Why(p).find("visible"), std::string::npos) << Why(p);
  p.target_visible = false;  // not seen: no bearing needed
  EXPECT_EQ(Why(p), "");
  p.bearing_rad = bounds::kMaxAbsBearingRad + 1e-6;  // but one that is given must be in range
  EXPECT_NE(Why(p).find("bearing_rad"), std::string::npos) << Why(p);
  p = BearingOnly();
  p.yaw_rad = bounds::kMaxAbsHeadingRad + 1e-6;
  EXPECT_NE(Why(p).find("yaw_rad"), std::string::npos) << Why(p);
}

TEST(ObservationValidation, GimballedGivesAllThreeJointsInRange) {
  EXPECT_EQ(Why(Gimballed()), "");
  EXPECT_TRUE(Gimballed().HasGimbal());
  for (double ObservationPacket::*field : {&ObservationPacket::gimbal_yaw_rad, &ObservationPacket::gimbal_roll_rad,
                                           &ObservationPacket::gimbal_pitch_rad}) {
    auto p = Gimballed();
    p.*field = kNaN;
    EXPECT_NE(Why(p).find("gimbal_"), std::string::npos) << "one joint missing: " << Why(p);
    EXPECT_NE(Why(p).find("all three"), std::string::npos) << Why(p);
    p = Gimballed();
    p.*field = bounds::kMaxAbsGimbalJointRad + 1e-6;
    EXPECT_NE(Why(p).find("gimbal_"), std::string::npos) << "joint out of range: " << Why(p);
    p.*field = -bounds::kMaxAbsGimbalJointRad + 1e-6;
    EXPECT_EQ(Why(p), "");
  }
  // A gimballed camera that does give a heading or bearing is held to their bounds.
  auto p = Gimballed();
  p.yaw_rad = 4.0;
  EXPECT_NE(Why(p).find("yaw_rad"), std::string::npos) << Why(p);
  p = Gimballed();
  p.bearing_rad = -2.0;
  EXPECT_NE(Why(p).find("bearing_rad"), std::string::npos) << Why(p);
  p.bearing_rad = -1.0;
  EXPECT_EQ(Why(p), "");
}

TEST(ObservationValidation, PositionBoundAndNullWhy) {
  auto p = Gimballed();
  p.gps_position.x() = bounds::kMaxAbsCoordinateM * 1.01;
  EXPECT_NE(Why(p).find("gps_position"), std::string::npos) << Why(p);
  EXPECT_FALSE(IsValid(p, nullptr));
  p = Gimballed();
  p.gimbal_roll_rad = kNaN;
  EXPECT_FALSE(IsValid(p, nullptr));
}

}  // namespace
}  // namespace swarmtrack::protocol
