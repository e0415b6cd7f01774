#include "swarmtrack/videography/shot.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace swarmtrack::videography {

namespace {
bool Fail(std::string* why, const std::string& text) {
  if (why != nullptr) *why = text;
  return false;
}
std::string In(const char* field, double lo, double hi, double got, bool open_lo = false) {
  std::ostringstream s;
  s << field << ": must be in " << (open_lo ? "(" : "[") << lo << ", " << hi << "] (got " << got << ")";
  return s.str();
}
}  // namespace

bool Shot::IsValid(std::string* why) const {
  if (!std::isfinite(theta_rad) || std::abs(theta_rad) > kPi / 2 + 1e-12)
    return Fail(why, In("theta_deg", -90, 90, RadToDeg(theta_rad)));
  if (!std::isfinite(psi_rad) || std::abs(psi_rad) > kPi + 1e-12)
    return Fail(why, In("psi_deg", -180, 180, RadToDeg(psi_rad)));
  if (!std::isfinite(rho_m) || rho_m <= 0.0 || rho_m > 1000.0) return Fail(why, In("rho_m", 0, 1000, rho_m, true));
  if (!std::isfinite(cx) || std::abs(cx) > 2.0) return Fail(why, In("cx", -2, 2, cx));
  if (!std::isfinite(cy) || std::abs(cy) > 2.0) return Fail(why, In("cy", -2, 2, cy));
  if (!std::isfinite(t0_s) || t0_s < 0.0 || t0_s > 1e6) return Fail(why, In("t0_s", 0, 1e6, t0_s));
  if (!std::isfinite(tf_s) || tf_s <= t0_s || tf_s > 1e6) return Fail(why, In("tf_s", t0_s, 1e6, tf_s, true));
  if (!std::isfinite(tau_s) || tau_s <= 0.0 || tau_s > tf_s - t0_s) {
    std::ostringstream s;
    s << "tau_s: must be in (0, tf_s - t0_s] = (0, " << tf_s - t0_s << "] (got " << tau_s << ")";
    return Fail(why, s.str());
  }
  return true;
}

Vec3 DesiredDirection(const Shot& shot, double target_heading_rad) {
  const double az = shot.psi_rad + target_heading_rad;
  return {std::cos(shot.theta_rad) * std::cos(az), std::cos(shot.theta_rad) * std::sin(az), std::sin(shot.theta_rad)};
}

double CImage(const Vec3& r_ct_camera, double cx, double cy) {
  const Vec3 desired(cx, cy, 1.0);
  return (desired.normalized() - r_ct_camera.normalized()).norm();
}

double CScale(const Vec3& r_ct_world, double rho_m) { return std::abs(r_ct_world.norm() - rho_m); }

double CAngle(const Vec3& r_ct_world, const Vec3& alpha_d) {
  return (-r_ct_world.normalized() - alpha_d.normalized()).norm();
}

OcclusionTerm OcclusionDv(const Vec3& camera_world, const Vec3& target_world, const Ellipsoid& obstacle) {
  OcclusionTerm out;
  const Vec3 a = obstacle.ToUnitVector(obstacle.centre - camera_world);  // r_co^o
  const Vec3 b = obstacle.ToUnitVector(target_world - camera_world);     // r_ct^o
  const double na2 = a.squaredNorm();
  if (na2 <= 1.0) {
    out.camera_inside = true;
    out.d_v = 1.0;
    return out;
  }
  const double na = std::sqrt(na2);
  const double ab = a.dot(b);
  if (!(ab / na > na - 1.0)) {
    out.guarded = true;
    return out;
  }
  // Perpendicular distance of the target from the cone axis; clamped at 0 against rounding.
  const double perp2 = std::max(0.0, b.squaredNorm() - ab * ab / na2);
  out.d_v = ab / std::sqrt(na2 * na2 - na2) - std::sqrt(perp2);
  return out;
}

double COcclusion(const Vec3& camera_world, const Vec3& target_world, const std::vector<Ellipsoid>& obstacles) {
  double sum = 0.0;
  for (const Ellipsoid& o : obstacles) {
    const double d = std::max(0.0, OcclusionDv(camera_world, target_world, o).d_v);
    sum += d * d;
  }
  return sum;
}

}  // namespace swarmtrack::videography
