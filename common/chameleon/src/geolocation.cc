#include "swarmtrack/chameleon/geolocation.h"

#include <algorithm>
#include <cmath>

namespace swarmtrack::chameleon {

namespace {
// A ray this close to the horizon would put the ground point thousands of ranges away, where
// the flat-earth assumption means nothing.
constexpr double kMinCosVerticality = 1e-9;
}  // namespace

core::Status GeolocateCentral(const CameraIntrinsics& cam, const Eigen::Vector2d& uv,
                        const Vec3& camera_position_w, double camera_yaw, Vec3* target_w,
                        double ground_z) {
  const double h = camera_position_w.z() - ground_z;
  if (!(h > 0.0)) return Fail(ErrorCode::kNoGroundIntersection, "the line of sight does not reach the ground");
  // Eq. (4): the zenithal camera's optical axis is vertical, so depth along z_{c0} equals h.
  const Vec3 p_c0 = h * BackProject(cam, uv);
  const Mat3 w_r_c0 = WorldFromPrimed() * RotZ(camera_yaw);
  *target_w = camera_position_w + w_r_c0 * p_c0;
  return core::Status::Ok();
}

core::Status GeolocateTracking(const CameraIntrinsics& cam, const Eigen::Vector2d& uv,
                         const Vec3& camera_position_w, const Mat3& c_prime_r_c, Vec3* target_w,
                         double ground_z) {
  const double h = camera_position_w.z() - ground_z;
  if (!(h > 0.0)) return Fail(ErrorCode::kNoGroundIntersection, "the line of sight does not reach the ground");
  const Vec3 m_cp = c_prime_r_c * BackProjectUnit(cam, uv);
  const double cos_gamma = m_cp.z();  // eq. (6)
  if (!(cos_gamma > kMinCosVerticality)) return Fail(ErrorCode::kNoGroundIntersection, "the line of sight does not reach the ground");
  *target_w = camera_position_w + (h / cos_gamma) * (WorldFromPrimed() * m_cp);  // eq. (7)
  return core::Status::Ok();
}

double Verticality(const Vec3& m_c_prime) {
  const double n = m_c_prime.norm();
  if (!(n > 0.0)) return kNaN;
  return std::acos(std::clamp(m_c_prime.z() / n, -1.0, 1.0));
}

core::Status AimAtDirection(const Vec3& m_c_prime, GimbalAngles* reference, double fallback_yaw) {
  const double n = m_c_prime.norm();
  if (!(n > 0.0) || !m_c_prime.allFinite()) return Fail(ErrorCode::kNoGroundIntersection, "the line of sight does not reach the ground");
  const Vec3 m = m_c_prime / n;
  if (!(m.z() > 0.0)) return Fail(ErrorCode::kNoGroundIntersection, "the line of sight does not reach the ground");
  const double horizontal = std::hypot(m.x(), m.y());
  // Eq. (8) with atan2 so the quadrant is right; straight down the yaw is immaterial.
  reference->yaw = horizontal > 1e-12 ? std::atan2(m.x(), -m.y()) : fallback_yaw;
  reference->roll = 0.0;                                 // eq. (9)
  reference->pitch = std::atan2(horizontal, m.z());      // eq. (10), acos(m_z) without its
                                                         // loss of precision near 0
  return core::Status::Ok();
}

core::Status AimFromImage(const CameraIntrinsics& cam, const Eigen::Vector2d& uv,
                    const Mat3& c_prime_r_c, GimbalAngles* reference) {
  const Vec3 m_cp = c_prime_r_c * BackProjectUnit(cam, uv);
  GimbalAngles current;
  const core::Status s = DecomposeGimbal(c_prime_r_c, &current);
  const double fallback = s == ErrorCode::kOk ? current.yaw : 0.0;
  return AimAtDirection(m_cp, reference, fallback);
}

core::Status AimFromCentral(const CameraIntrinsics& central, const Eigen::Vector2d& uv_central,
                      double h, double camera_yaw, const Vec3& offset_c0_ci,
                      GimbalAngles* reference, Vec3* target_ci_prime) {
  if (!(h > 0.0)) return Fail(ErrorCode::kNoGroundIntersection, "the line of sight does not reach the ground");
  const Vec3 p_c0 = h * BackProject(central, uv_central);              // eq. (4)
  const Vec3 p_ci_prime = RotZ(camera_yaw) * p_c0 - offset_c0_ci;     // eq. (11)
  if (target_ci_prime) *target_ci_prime = p_ci_prime;
  return AimAtDirection(p_ci_prime, reference);
}

Vec3 CameraOffsetInCentralPrimed(const Mat3& rotation_w_b, const Vec3& offset_b_c0,
                                 const Vec3& offset_b_ci) {
  return WorldFromPrimed().transpose() * rotation_w_b * (offset_b_ci - offset_b_c0);
}

}  // namespace swarmtrack::chameleon
