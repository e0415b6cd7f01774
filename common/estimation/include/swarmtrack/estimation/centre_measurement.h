#pragma once
/// Centre measurement of §3.1, eq. (2)-(3).

#include <string>

#include "swarmtrack/core/types.h"

namespace swarmtrack::estimation {

struct CentreMeasurementParams {
  /// Gain kappa of eq. (2). The paper recommends kappa > 5 (whiteness of the noise, §4).
  double kappa = 6.0;
  /// Saturation Lambda of eq. (3), 0 < Lambda < 2. The saturation is active whenever kappa > Lambda,
  /// the step is then Lambda * r |sin eta| towards the line of sight; Lambda = 1 lands on it.
  double saturation = 1.0;
  /// Lambda of the dynamic algorithm, both stages (0: the same as `saturation`). Its filter
  /// smooths, so the measure can go all the way to the line of sight (Lambda = 1) and the rough
  /// approaching stage is short, while in the static algorithm Lambda < 1 is the only smoothing.
  double dynamic_saturation = 0.0;
  /// WLS weight of m_i: std across the line of sight is Lambda * rho * sigma_los (rho = distance to
  /// the centre); along it m_i carries only the old centre, so its std is this many times larger
  /// (1 = isotropic weights; larger makes the WLS a least-squares intersection of the lines).
  double along_los_ratio = 1.0;
  bool IsValid(std::string* why) const;
};

/// Result of eq. (2) with the step length it took (m) and whether the saturation was active.
struct CentreMeasurement {
  Vec2 measure = Vec2::Constant(kNaN);  ///< m_i, W, m
  double step_m = 0.0;                  ///< |m_i - p_hat_i|
  Vec2 line_of_sight = Vec2::UnitX();   ///< unit direction of the measured line of sight
  bool saturated = false;
};

/// Eq. (2): m_i = p_hat_i + l_perp sat_[-lambda, lambda](kappa r sin eta), lambda = Lambda r |sin eta|.
///
/// `centre` is p_hat_i, `vehicle` the GPS position, and the line of sight leaves the vehicle with
/// heading `yaw + bearing` (measured camera heading plus measured eta). We evaluate r |sin eta| as
/// the distance from the centre to the measured line of sight, which is the same number when the
/// vehicle is on its orbit with the camera axis on the centre (the paper's assumption) and keeps
/// the geometry of Fig. 2 exact when the vehicle is off the circle (approach, rendezvous).
CentreMeasurement ComputeCentreMeasurement(const CentreMeasurementParams& params, const Vec2& centre,
                                           const Vec2& vehicle, double yaw_rad, double bearing_rad);

/// Point on the line of sight at distance `distance_m` from the vehicle: the first guess of a
/// vehicle that sees the target before it has any centre estimate (rendezvous case 2).
Vec2 PointOnLineOfSight(const Vec2& vehicle, double yaw_rad, double bearing_rad, double distance_m);

}  // namespace swarmtrack::estimation
