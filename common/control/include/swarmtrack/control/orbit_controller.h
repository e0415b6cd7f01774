#pragma once
/// Distributed positioning of §5: each vehicle flies a circle of radius r around its own centre
/// estimate, rotating (Corollary 1: needed for n < 3 and against FOV deadlocks) and spacing itself
/// evenly with the neighbours on the same circle (Zhao et al.: equal spacing is optimal), while
/// the circle translates with the estimated target velocity.

#include <span>
#include <string>

#include "swarmtrack/control/setpoint.h"
#include "swarmtrack/core/types.h"

namespace swarmtrack::control {

struct OrbitParams {
  double radius_m = 15.0;            ///< r
  double altitude_m = 10.0;          ///< flight altitude, m
  double angular_speed_radps = 0.2;  ///< nominal rotation rate omega_0, rad/s (CCW)
  /// Gain on the spacing error: omega_i = omega_0 + k (gap_ahead - gap_behind) / 2, 1/s.
  double spacing_gain = 0.5;
  /// Neighbours farther than this from our circle are not on it and do not count for spacing, m.
  double on_circle_tolerance_m = 5.0;
  bool IsValid(std::string* why) const;
};

/// A neighbour as known from its broadcast state.
struct Neighbour {
  VehicleId id = kInvalidVehicle;
  Vec2 position = Vec2::Zero();
};

/// Orbit phase of `position` around `centre`, rad.
double OrbitPhase(const Vec2& centre, const Vec2& position);

/// Angular rate for vehicle at `position` given its neighbours, from the gaps to the nearest
/// neighbour ahead and behind on the circle (CCW order).
double SpacedAngularRate(const OrbitParams& params, const Vec2& centre, const Vec2& position,
                         std::span<const Neighbour> neighbours);

/// Setpoint one step `dt_s` ahead on the circle around `centre` moving at `centre_velocity`.
Setpoint OrbitSetpoint(const OrbitParams& params, const Vec2& centre, const Vec2& centre_velocity,
                       const Vec2& position, std::span<const Neighbour> neighbours, double dt_s);

}  // namespace swarmtrack::control
