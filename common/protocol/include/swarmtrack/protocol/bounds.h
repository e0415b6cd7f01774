#pragma once
/// The value bounds protocol::IsValid applies, one per kind of field, shared by every check of a
/// packet that arrived from outside the process (validation.cc, videography_validation.cc) and by
/// anyone who wants to know what a receiver will accept. A value outside its bound is rejected
/// with a reason naming the field.

#include "swarmtrack/core/types.h"

namespace swarmtrack::protocol::bounds {

/// |x| of any position or coordinate in W [m]: beyond this it is not from any scenario we can run
/// (and would overflow later sums).
inline constexpr double kMaxAbsCoordinateM = 1.0e6;
/// |v| per axis of any velocity [m/s].
inline constexpr double kMaxSpeedMps = 1.0e3;
/// Times within a run (videography schedules) [s].
inline constexpr double kMaxTimeS = 1.0e6;
/// |yaw| of a heading in W [rad]: (-pi, pi] plus rounding.
inline constexpr double kMaxAbsHeadingRad = kPi + 1e-9;
/// |eta| of a bearing in the camera frame [rad]: no camera sees behind itself.
inline constexpr double kMaxAbsBearingRad = kPi / 2.0;
/// |angle| of a gimbal joint (yaw, roll, pitch) relative to the airframe [rad].
inline constexpr double kMaxAbsGimbalJointRad = kPi + 1e-9;

}  // namespace swarmtrack::protocol::bounds
