#include "swarmtrack/chameleon/gimbal.h"

#include <algorithm>
#include <cmath>

namespace swarmtrack::chameleon {

Mat3 GimbalRotation(const GimbalAngles& a) { return RotZ(a.yaw) * RotY(a.roll) * RotX(a.pitch); }

core::Status DecomposeGimbal(const Mat3& r, GimbalAngles* angles, double lock_tolerance) {
  // R(2,0) = -sin(phi); R(2,1) = cos(phi) sin(gamma); R(2,2) = cos(phi) cos(gamma);
  // R(1,0) = sin(psi) cos(phi); R(0,0) = cos(psi) cos(phi).
  const double s_phi = std::clamp(-r(2, 0), -1.0, 1.0);
  const double c_phi = std::hypot(r(2, 1), r(2, 2));
  if (c_phi < lock_tolerance) {
    // With cos(phi) = 0 the matrix only depends on gamma - psi*sign(phi); report it as pitch.
    angles->roll = s_phi > 0 ? kPi / 2 : -kPi / 2;
    angles->yaw = 0.0;
    angles->pitch = s_phi > 0 ? std::atan2(r(0, 1), r(1, 1)) : std::atan2(-r(0, 1), r(1, 1));
    return Fail(ErrorCode::kGimbalLock, "gimbal lock: the roll joint is at +-pi/2");
  }
  angles->roll = std::atan2(s_phi, c_phi);
  angles->yaw = std::atan2(r(1, 0), r(0, 0));
  angles->pitch = std::atan2(r(2, 1), r(2, 2));
  return core::Status::Ok();
}

namespace {
// Body attitude seen from the C' frames: ^{c'}R_{base} for a gimbal base whose zero pose looks
// along -z_b, i.e. Rot_x(pi)^T ^wR_b Rot_x(pi).
Mat3 BaseInPrimed(const Mat3& rotation_w_b) {
  const Mat3 f = WorldFromPrimed();
  return f.transpose() * rotation_w_b * f;
}
}  // namespace

Mat3 CameraFromJoints(const Mat3& rotation_w_b, const GimbalAngles& joints) {
  return BaseInPrimed(rotation_w_b) * GimbalRotation(joints);
}

core::Status TrackingGimbalJoints(const Mat3& rotation_w_b, const Mat3& desired_c_prime_c,
                            GimbalAngles* joints, double lock_tolerance) {
  const Mat3 rel = BaseInPrimed(rotation_w_b).transpose() * desired_c_prime_c;
  return DecomposeGimbal(rel, joints, lock_tolerance);
}

core::Status CentralGimbalJoints(const Mat3& rotation_w_b, CentralGimbalSolution* solution,
                           double lock_tolerance) {
  // Zenithal means ^{c'}R_c e3 = e3, so Rot_y(phi) Rot_x(gamma) e3 = N^T e3 with N the base
  // attitude in C'; Rot_y(phi) Rot_x(gamma) e3 = [sin(phi) cos(gamma), -sin(gamma), cos(phi) cos(gamma)].
  const Mat3 n = BaseInPrimed(rotation_w_b);
  const Vec3 v = n.transpose() * Vec3::UnitZ();
  const double c_gamma = std::hypot(v.x(), v.z());
  solution->pitch = std::atan2(-v.y(), c_gamma);
  if (c_gamma < lock_tolerance) {
    solution->roll = 0.0;
    solution->camera_yaw = 0.0;
    return Fail(ErrorCode::kGimbalLock, "gimbal lock: the roll joint is at +-pi/2");
  }
  solution->roll = std::atan2(v.x(), v.z());
  const Mat3 q = n * RotY(solution->roll) * RotX(solution->pitch);
  solution->camera_yaw = std::atan2(q(1, 0), q(0, 0));
  return core::Status::Ok();
}

}  // namespace swarmtrack::chameleon
