#pragma once
/// Gimbals of §3.3: the 3-DOF tracking gimbal (yaw psi about z, then roll phi about the new y,
/// then pitch gamma about the resulting x) and the 2-DOF zenithal gimbal of the central camera.
///
/// Two kinds of angles appear. *Inertial* angles describe ^{c'}R_c = Rot_z(psi) Rot_y(phi)
/// Rot_x(gamma), the camera orientation relative to the fixed C' frame (what the camera IMU
/// reports and what §3.5 prescribes). *Joint* angles are what the motors must set, relative to
/// the airframe: the gimbal base is fixed to B and, with all joints at zero, the camera looks
/// along -z_b, i.e. ^bR_c = Rot_x(pi) Rot_z(psi_j) Rot_y(phi_j) Rot_x(gamma_j). For a level
/// body with zero yaw both sets coincide.

#include "swarmtrack/chameleon/camera.h"
#include "swarmtrack/chameleon/status.h"

namespace swarmtrack::chameleon {

/// Euler angles of the tracking gimbal [rad].
struct GimbalAngles {
  double yaw = 0.0;    ///< psi, about z
  double roll = 0.0;   ///< phi, about the new y; the singularity is at +-pi/2
  double pitch = 0.0;  ///< gamma, about the resulting x
};

/// Rot_z(yaw) Rot_y(roll) Rot_x(pitch).
Mat3 GimbalRotation(const GimbalAngles& a);

/// Decomposes R = Rot_z(psi) Rot_y(phi) Rot_x(gamma). Returns kGimbalLock when |cos phi| is
/// below lock_tolerance: then only psi -+ gamma is observable; *angles gets phi = +-pi/2, the
/// combination in pitch, yaw = 0.
core::Status DecomposeGimbal(const Mat3& r, GimbalAngles* angles, double lock_tolerance = 1e-9);

/// Joint angles of a tracking gimbal (base fixed to the body) that realise the inertial
/// orientation ^{c'}R_c = desired_c_prime_c while the body has attitude ^wR_b.
/// kGimbalLock when the middle joint would sit at +-pi/2.
core::Status TrackingGimbalJoints(const Mat3& rotation_w_b, const Mat3& desired_c_prime_c,
                            GimbalAngles* joints, double lock_tolerance = 1e-9);

/// Joint angles of the 2-DOF central gimbal (roll about y, then pitch about x; no yaw joint).
struct CentralGimbalSolution {
  double roll = 0.0;        ///< phi_j [rad]
  double pitch = 0.0;       ///< gamma_j [rad]
  double camera_yaw = 0.0;  ///< resulting psi_{c0}: ^{c'_0}R_{c_0} = Rot_z(camera_yaw) [rad]
};

/// Keeps the central camera exactly zenithal (z_{c0} = -z_W) for body attitude ^wR_b. Without a
/// yaw joint the camera yaw follows the body: for a level body camera_yaw = -psi_b (§3.4.1).
/// kGimbalLock if the body is tilted by pi/2 (the joints cannot reach the vertical uniquely).
core::Status CentralGimbalJoints(const Mat3& rotation_w_b, CentralGimbalSolution* solution,
                           double lock_tolerance = 1e-9);

/// ^{c'}R_c of a camera whose gimbal base is fixed to the body with the given joint angles.
Mat3 CameraFromJoints(const Mat3& rotation_w_b, const GimbalAngles& joints);

}  // namespace swarmtrack::chameleon
