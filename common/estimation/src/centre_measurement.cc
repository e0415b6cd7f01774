#include "swarmtrack/estimation/centre_measurement.h"

#include <algorithm>
#include <cmath>

namespace swarmtrack::estimation {

bool CentreMeasurementParams::IsValid(std::string* why) const {
  if (!(kappa > 0.0) || !std::isfinite(kappa)) {
    if (why != nullptr) *why = "measurement.kappa must be > 0";
    return false;
  }
  if (!(saturation > 0.0) || !(saturation < 2.0)) {
    if (why != nullptr) *why = "measurement.saturation (Lambda) must be in (0, 2)";
    return false;
  }
  if (dynamic_saturation != 0.0 && (!(dynamic_saturation > 0.0) || !(dynamic_saturation < 2.0))) {
    if (why != nullptr) *why = "measurement.dynamic_saturation must be 0 (same as saturation) or in (0, 2)";
    return false;
  }
  if (!(along_los_ratio >= 1.0) || along_los_ratio > 1e6) {
    if (why != nullptr) *why = "measurement.along_los_ratio must be in [1, 1e6]";
    return false;
  }
  return true;
}

CentreMeasurement ComputeCentreMeasurement(const CentreMeasurementParams& params, const Vec2& centre,
                                           const Vec2& vehicle, double yaw_rad, double bearing_rad) {
  const double heading = yaw_rad + bearing_rad;
  const Vec2 los(std::cos(heading), std::sin(heading));
  const Vec2 w = centre - vehicle;
  const Vec2 off_line = w - w.dot(los) * los;  // from the line of sight to the centre
  const double distance = off_line.norm();     // r |sin eta|
  CentreMeasurement out;
  out.measure = centre;
  out.line_of_sight = los;
  if (distance <= 0.0) return out;
  const Vec2 l_perp = -off_line / distance;  // towards the line of sight
  const double unsaturated = params.kappa * distance;
  const double limit = params.saturation * distance;
  out.saturated = unsaturated > limit;
  out.step_m = std::min(unsaturated, limit);
  out.measure = centre + out.step_m * l_perp;
  return out;
}

Vec2 PointOnLineOfSight(const Vec2& vehicle, double yaw_rad, double bearing_rad, double distance_m) {
  const double heading = yaw_rad + bearing_rad;
  return vehicle + distance_m * Vec2(std::cos(heading), std::sin(heading));
}

}  // namespace swarmtrack::estimation
