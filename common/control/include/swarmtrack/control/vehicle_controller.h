#pragma once
/// One vehicle's guidance: orbit around the estimated target when it has an estimate (§5), random
/// patrol otherwise (§6.2). Rendezvous needs nothing more: a vehicle that hears a tracking
/// neighbour receives the team's estimate through consensus (case 1) and flies to that circle; a
/// vehicle that sees the target makes its own estimate (case 2); both together is case 3.

#include <span>

#include "swarmtrack/control/orbit_controller.h"
#include "swarmtrack/control/patrol.h"
#include "swarmtrack/core/random.h"

namespace swarmtrack::control {

struct GuidanceInput {
  Vec2 position = Vec2::Zero();  ///< own GPS position, W, m
  bool has_estimate = false;
  Vec2 centre = Vec2::Zero();           ///< estimated target position, W, m
  Vec2 centre_velocity = Vec2::Zero();  ///< estimated target velocity, W, m/s
};

class VehicleController {
 public:
  VehicleController(VehicleId id, std::uint64_t seed, const OrbitParams& orbit, const PatrolParams& patrol);

  /// Setpoint for the end of the next interval of `dt_s`.
  Setpoint Compute(const GuidanceInput& input, std::span<const Neighbour> neighbours, double dt_s);

  bool patrolling() const { return patrolling_; }
  const OrbitParams& orbit() const { return orbit_; }

 private:
  OrbitParams orbit_;
  PatrolParams patrol_;
  PatrolState patrol_state_;
  Rng patrol_rng_;
  bool patrolling_ = true;
};

}  // namespace swarmtrack::control
