#pragma once
/// Flat-earth target geolocation (§3.4), target aiming (§3.5) and initial aiming from the
/// central camera (§3.6). The ground is the plane z_W = ground_z.

#include "swarmtrack/chameleon/camera.h"
#include "swarmtrack/chameleon/gimbal.h"
#include "swarmtrack/chameleon/status.h"

namespace swarmtrack::chameleon {

/// §3.4.1, eqs. (2)-(4): target position ^wp_t [m] from its pixel in the zenithal central camera.
/// camera_position_w = ^wp_{c0}; camera_yaw = psi_{c0} with ^{c'_0}R_{c0} = Rot_z(camera_yaw)
/// (= -psi_b for a body-locked yaw). h = z_{c0} - ground_z must be > 0.
core::Status GeolocateCentral(const CameraIntrinsics& cam, const Eigen::Vector2d& uv,
                        const Vec3& camera_position_w, double camera_yaw, Vec3* target_w,
                        double ground_z = 0.0);

/// §3.4.2, eq. (7): target position from a tracking camera with inertial orientation
/// ^{c'}R_c. kNoGroundIntersection when the ray points at or above the horizon.
core::Status GeolocateTracking(const CameraIntrinsics& cam, const Eigen::Vector2d& uv,
                         const Vec3& camera_position_w, const Mat3& c_prime_r_c, Vec3* target_w,
                         double ground_z = 0.0);

/// Verticality gamma_t [rad] of a line of sight ^{c'}m (eq. 6): acos(e3^T ^{c'}m / ||^{c'}m||).
double Verticality(const Vec3& m_c_prime);

/// Eqs. (8)-(10): inertial reference angles that put the target on the optical axis, with
/// zero inertial roll: psi = atan2(m_x, -m_y), phi = 0, gamma = acos(m_z), for the direction
/// ^{c'}m (any length > 0). When the target is straight below, yaw is free: keep fallback_yaw.
/// kNoGroundIntersection if m_z <= 0 (the paper's gamma in (-pi/2, pi/2) excludes it).
core::Status AimAtDirection(const Vec3& m_c_prime, GimbalAngles* reference, double fallback_yaw = 0.0);

/// §3.5: aims from the target's pixel (u, v) in the tracking camera itself, whose current
/// inertial orientation is ^{c'}R_c.
core::Status AimFromImage(const CameraIntrinsics& cam, const Eigen::Vector2d& uv,
                    const Mat3& c_prime_r_c, GimbalAngles* reference);

/// §3.6, eq. (11): initial aiming of tracking camera i from the target's pixel in the central
/// camera. h = altitude of C_0 above the ground [m]; camera_yaw as in GeolocateCentral;
/// offset_c0_ci = ^{c'_0}p_{c'_i}, the nodal point of camera i relative to C_0 expressed in the
/// (W'-oriented) C'_0 frame [m]. Writes ^{c'_i}p_t to *target_ci_prime if non-null.
core::Status AimFromCentral(const CameraIntrinsics& central, const Eigen::Vector2d& uv_central,
                      double h, double camera_yaw, const Vec3& offset_c0_ci,
                      GimbalAngles* reference, Vec3* target_ci_prime = nullptr);

/// ^{c'_0}p_{c'_i} = Rot_x(pi)^T ^wR_b (^bp_{ci} - ^bp_{c0}) for body-frame mounting offsets.
Vec3 CameraOffsetInCentralPrimed(const Mat3& rotation_w_b, const Vec3& offset_b_c0,
                                 const Vec3& offset_b_ci);

}  // namespace swarmtrack::chameleon
