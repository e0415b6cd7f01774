#include "swarmtrack/control/patrol.h"

#include <cmath>

namespace swarmtrack::control {

bool PatrolParams::IsValid(std::string* why) const {
  auto fail = [why](const char* m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!area_min.allFinite() || !area_max.allFinite() || (area_max.array() <= area_min.array()).any()) {
    return fail("patrol area must be finite with max > min");
  }
  if (!(speed_mps > 0.0) || speed_mps > 100.0) return fail("patrol.speed_mps must be in (0, 100]");
  if (!(reached_m > 0.0)) return fail("patrol.reached_m must be > 0");
  return true;
}

Setpoint PatrolSetpoint(const PatrolParams& params, double altitude_m, const Vec2& position, PatrolState& state,
                        Rng& rng, double dt_s) {
  while (!state.has_waypoint || (state.waypoint - position).norm() < params.reached_m) {
    state.waypoint = Vec2(rng.Uniform(params.area_min.x(), params.area_max.x()),
                          rng.Uniform(params.area_min.y(), params.area_max.y()));
    state.has_waypoint = true;
  }
  const Vec2 to_go = state.waypoint - position;
  const double distance = to_go.norm();
  const Vec2 dir = to_go / distance;
  const double travel = std::min(distance, params.speed_mps * dt_s);
  Setpoint sp;
  sp.position << position + travel * dir, altitude_m;
  sp.velocity << (travel < distance ? params.speed_mps : distance / dt_s) * dir, 0.0;
  sp.look_at = state.waypoint;
  return sp;
}

}  // namespace swarmtrack::control
