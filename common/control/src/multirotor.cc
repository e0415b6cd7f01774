#include "swarmtrack/control/multirotor.h"

#include <cmath>

namespace swarmtrack::control {

bool MultirotorParams::IsValid(std::string* why) const {
  auto fail = [why](const char* m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!(max_speed_mps > 0.0) || max_speed_mps > 200.0) return fail("vehicle.max_speed_mps must be in (0, 200]");
  if (!(max_accel_mps2 > 0.0) || max_accel_mps2 > 100.0) return fail("vehicle.max_accel_mps2 must be in (0, 100]");
  if (!(position_gain > 0.0) || !(velocity_gain > 0.0)) return fail("vehicle gains must be > 0");
  if (!(substep_s > 0.0) || substep_s > 0.1) return fail("vehicle.substep_s must be in (0, 0.1]");
  return true;
}

namespace {
template <typename V>
V ClampNorm(const V& v, double limit) {
  const double n = v.norm();
  return n > limit ? V(v * (limit / n)) : v;
}
}  // namespace

MultirotorState StepMultirotor(const MultirotorParams& params, const MultirotorState& state, const Setpoint& setpoint,
                               double dt_s) {
  const int substeps = std::max(1, static_cast<int>(std::ceil(dt_s / params.substep_s - 1e-9)));
  const double h = dt_s / substeps;
  MultirotorState s = state;
  // The setpoint refers to the end of the interval; walk the reference back along its velocity.
  Vec2 ref = setpoint.position.head<2>() - dt_s * setpoint.velocity.head<2>();
  const Vec2 ff = setpoint.velocity.head<2>();
  for (int k = 0; k < substeps; ++k) {
    ref += h * ff;
    const Vec2 p = s.position.head<2>();
    const Vec2 v = s.velocity.head<2>();
    const Vec2 v_cmd = ClampNorm(Vec2(ff + params.position_gain * (ref - p)), params.max_speed_mps);
    const Vec2 a = ClampNorm(Vec2(params.velocity_gain * (v_cmd - v)), params.max_accel_mps2);
    const Vec2 v_next = ClampNorm(Vec2(v + h * a), params.max_speed_mps);
    s.position.head<2>() = p + 0.5 * h * (v + v_next);
    s.velocity.head<2>() = v_next;
  }
  s.position.z() = setpoint.position.z();
  s.velocity.z() = 0.0;
  const Vec2 to_look = setpoint.look_at - s.position.head<2>();
  if (to_look.norm() > 1e-6) s.camera_yaw_rad = std::atan2(to_look.y(), to_look.x());
  return s;
}

}  // namespace swarmtrack::control
