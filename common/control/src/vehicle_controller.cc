#include "swarmtrack/control/vehicle_controller.h"

namespace swarmtrack::control {

VehicleController::VehicleController(VehicleId id, std::uint64_t seed, const OrbitParams& orbit,
                                     const PatrolParams& patrol)
    : orbit_(orbit), patrol_(patrol), patrol_rng_(Rng::Stream(seed, StreamPurpose::kPatrol, {id})) {}

Setpoint VehicleController::Compute(const GuidanceInput& input, std::span<const Neighbour> neighbours, double dt_s) {
  patrolling_ = !input.has_estimate;
  if (patrolling_) return PatrolSetpoint(patrol_, orbit_.altitude_m, input.position, patrol_state_, patrol_rng_, dt_s);
  patrol_state_.has_waypoint = false;  // a new search starts afresh
  return OrbitSetpoint(orbit_, input.centre, input.centre_velocity, input.position, neighbours, dt_s);
}

}  // namespace swarmtrack::control
