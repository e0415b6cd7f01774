#pragma once
/// Random point-to-point patrol of a rectangular area (§2.2, §6.2) while no target is known.

#include <string>

#include "swarmtrack/control/setpoint.h"
#include "swarmtrack/core/random.h"
#include "swarmtrack/core/types.h"

namespace swarmtrack::control {

struct PatrolParams {
  Vec2 area_min = Vec2(-100.0, -100.0);  ///< W, m
  Vec2 area_max = Vec2(100.0, 100.0);    ///< W, m
  double speed_mps = 8.0;
  double reached_m = 2.0;  ///< a waypoint closer than this is reached
  bool IsValid(std::string* why) const;
};

/// Explicit patrol state: the current waypoint.
struct PatrolState {
  bool has_waypoint = false;
  Vec2 waypoint = Vec2::Zero();
};

/// Next setpoint of the patrol; draws a new waypoint from `rng` (kPatrol stream) when needed. The
/// camera looks where the vehicle goes.
Setpoint PatrolSetpoint(const PatrolParams& params, double altitude_m, const Vec2& position, PatrolState& state,
                        Rng& rng, double dt_s);

}  // namespace swarmtrack::control
