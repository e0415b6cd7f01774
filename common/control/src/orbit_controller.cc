#include "swarmtrack/control/orbit_controller.h"

#include <cmath>
#include <limits>

namespace swarmtrack::control {

bool OrbitParams::IsValid(std::string* why) const {
  auto fail = [why](const char* m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!(radius_m > 0.0) || radius_m > 1e4) return fail("orbit.radius_m must be in (0, 10000]");
  if (!std::isfinite(altitude_m) || altitude_m < 0.0) return fail("orbit.altitude_m must be >= 0");
  if (!std::isfinite(angular_speed_radps) || std::abs(angular_speed_radps) > 10.0) {
    return fail("orbit.angular_speed_radps must be in [-10, 10]");
  }
  if (!(spacing_gain >= 0.0) || spacing_gain > 10.0) return fail("orbit.spacing_gain must be in [0, 10]");
  if (!(on_circle_tolerance_m > 0.0)) return fail("orbit.on_circle_tolerance_m must be > 0");
  return true;
}

double OrbitPhase(const Vec2& centre, const Vec2& position) {
  const Vec2 d = position - centre;
  return std::atan2(d.y(), d.x());
}

double SpacedAngularRate(const OrbitParams& params, const Vec2& centre, const Vec2& position,
                         std::span<const Neighbour> neighbours) {
  const double own = OrbitPhase(centre, position);
  double ahead = std::numeric_limits<double>::infinity();
  double behind = std::numeric_limits<double>::infinity();
  for (const Neighbour& n : neighbours) {
    const double dist = (n.position - centre).norm();
    if (std::abs(dist - params.radius_m) > params.on_circle_tolerance_m) continue;
    double gap = WrapPi(OrbitPhase(centre, n.position) - own);  // (-pi, pi]
    if (gap < 0.0) gap += 2.0 * kPi;                            // [0, 2pi): CCW distance ahead
    if (gap <= 1e-9) continue;                                  // same phase: no information
    ahead = std::min(ahead, gap);
    behind = std::min(behind, 2.0 * kPi - gap);
  }
  if (!std::isfinite(ahead)) return params.angular_speed_radps;
  // Rotating CCW: a larger gap ahead means we should speed up to close it.
  const double direction = params.angular_speed_radps >= 0.0 ? 1.0 : -1.0;
  return params.angular_speed_radps + direction * params.spacing_gain * 0.5 * (ahead - behind);
}

Setpoint OrbitSetpoint(const OrbitParams& params, const Vec2& centre, const Vec2& centre_velocity,
                       const Vec2& position, std::span<const Neighbour> neighbours, double dt_s) {
  const double rate = SpacedAngularRate(params, centre, position, neighbours);
  const double phase = OrbitPhase(centre, position) + rate * dt_s;
  const Vec2 radial(std::cos(phase), std::sin(phase));
  const Vec2 tangent(-radial.y(), radial.x());
  const Vec2 next_centre = centre + dt_s * centre_velocity;
  Setpoint sp;
  sp.position << next_centre + params.radius_m * radial, params.altitude_m;
  sp.velocity << centre_velocity + rate * params.radius_m * tangent, 0.0;
  // The camera axis points along the radius towards the centre (Fig. 1).
  sp.look_at = next_centre;
  return sp;
}

}  // namespace swarmtrack::control
