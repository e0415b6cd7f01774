#pragma once
/// Multirotor plant with its trajectory follower.
///
/// Documented simplification of Mahony, Kumar & Corke (2012): with a well-tuned attitude loop a
/// multirotor tracks a commanded acceleration with a short lag, and what limits a trajectory is
/// speed and tilt (acceleration). We model the translational dynamics as a point mass whose
/// acceleration follows a PD trajectory follower, saturated at `max_accel_mps2` (tilt limit,
/// a = g tan(tilt)) and `max_speed_mps` (13 m/s, the Parrot's limit of §6). Altitude and the camera
/// gimbal track their references exactly.

#include <string>

#include "swarmtrack/control/setpoint.h"
#include "swarmtrack/core/types.h"

namespace swarmtrack::control {

struct MultirotorParams {
  double max_speed_mps = 13.0;
  double max_accel_mps2 = 8.0;
  double position_gain = 1.5;  ///< 1/s, follower: v_cmd = v_ff + k_p (p_ref - p)
  double velocity_gain = 4.0;  ///< 1/s, a = k_v (v_cmd - v)
  double substep_s = 0.01;     ///< integration step, s
  bool IsValid(std::string* why) const;
};

struct MultirotorState {
  Vec3 position = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();
  double camera_yaw_rad = 0.0;
};

/// Integrates the plant for `dt_s` towards the (moving) setpoint; the reference moves with the
/// setpoint's feed-forward velocity during the interval.
MultirotorState StepMultirotor(const MultirotorParams& params, const MultirotorState& state, const Setpoint& setpoint,
                               double dt_s);

}  // namespace swarmtrack::control
