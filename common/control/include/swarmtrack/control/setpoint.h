#pragma once
#include "swarmtrack/core/types.h"

namespace swarmtrack::control {

/// Reference for the trajectory follower and the camera gimbal.
struct Setpoint {
  Vec3 position = Vec3::Zero();  ///< W, m
  Vec3 velocity = Vec3::Zero();  ///< feed-forward, W, m/s
  /// The gimbal keeps the camera axis on this point (the orbit centre, or where the vehicle
  /// goes), W, m: pointing from where the vehicle really is, not from where it should be.
  Vec2 look_at = Vec2::Zero();
};

}  // namespace swarmtrack::control
