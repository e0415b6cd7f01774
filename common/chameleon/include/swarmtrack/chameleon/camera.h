#pragma once
/// Pinhole camera model and reference frames of the flying-chameleon agent (paper §3.1-3.2).
///
/// Frames (all right-handed):
///  - W   world, East-North-Up, on the ground plane (z = 0 is the flat earth).
///  - W'  W rotated by pi about x_W: x east, y south, z down. ^wR_{w'} = Rot_x(pi).
///  - B   vehicle body, attached to the airframe; ^wR_b is the vehicle attitude (z_b up when level).
///  - C_i camera i (i = 0 central, 1..n tracking): z along the optical axis, x to the image's
///        right (u), y down the image (v).
///  - C'_i origin at C_i's nodal point, orientation of W' (^{w'}R_{c'_i} = I): a camera with all
///        gimbal angles zero looks straight down with C_i = C'_i.

#include <Eigen/Core>
#include <optional>
#include <string>

#include "swarmtrack/chameleon/status.h"
#include "swarmtrack/core/types.h"

namespace swarmtrack::chameleon {

using Mat3 = Eigen::Matrix3d;

/// Elementary rotations (active, angle in rad).
Mat3 RotX(double angle_rad);
Mat3 RotY(double angle_rad);
Mat3 RotZ(double angle_rad);

/// ^wR_{w'} = ^wR_{c'_i} = Rot_x(pi): the constant rotation from any C' frame to W.
Mat3 WorldFromPrimed();

/// Intrinsic parameters of one pinhole camera (§3.2). Lengths in metres, pixel counts in pixels.
struct CameraIntrinsics {
  double sensor_width_m = 6.17e-3;   ///< omega_s
  double sensor_height_m = 4.55e-3;  ///< h_s
  int n_pix_w = 4000;                ///< nPix_w
  int n_pix_h = 3000;                ///< nPix_h
  double focal_m = 0.05;             ///< f
  double skew = 0.0;                 ///< s (dimensionless; A(0,1) = s * f_w)
  double u0_pix = 2000.0;            ///< principal point u_0
  double v0_pix = 1500.0;            ///< principal point v_0

  /// Checks every field is finite and physically meaningful; on failure names the field in *why.
  bool IsValid(std::string* why) const;

  /// rho_w = omega_s / nPix_w [m/pix].
  double PixelWidth() const { return sensor_width_m / n_pix_w; }
  /// rho_h = h_s / nPix_h [m/pix].
  double PixelHeight() const { return sensor_height_m / n_pix_h; }
  /// f_w = f / rho_w [pix].
  double FocalWidthPix() const { return focal_m / PixelWidth(); }
  /// f_h = f / rho_h [pix].
  double FocalHeightPix() const { return focal_m / PixelHeight(); }

  /// A = [[f_w, s f_w, u0], [0, f_h, v0], [0, 0, 1]].
  Mat3 Matrix() const;

  /// Centred principal point and a square-ish default sensor for focal length f [m].
  static CameraIntrinsics WithFocal(double focal_m);
};

/// Eq. (1): pixel [u, v] of a point ^cp expressed in the camera frame [m]. kBehindCamera if
/// ^cp_z <= 0 (the projection would be mirrored).
core::Status Project(const CameraIntrinsics& cam, const Vec3& p_c, Eigen::Vector2d* uv);

/// ^cm' = A^{-1} [u, v, 1]^T: back-projected ray with third component exactly 1, so that the
/// point at depth z_c is z_c * ^cm' (eq. 4).
Vec3 BackProject(const CameraIntrinsics& cam, const Eigen::Vector2d& uv);

/// ^cm = ^cm' / ||^cm'||: unit line of sight on S^2.
Vec3 BackProjectUnit(const CameraIntrinsics& cam, const Eigen::Vector2d& uv);

/// Pose of the vehicle body in W.
struct BodyPose {
  Vec3 position_w = Vec3::Zero();   ///< ^wp_b [m]
  Mat3 rotation_w_b = Mat3::Identity();  ///< ^wR_b

  /// ^wp_{c}: nodal point of a camera mounted at ^bp_c [m] (body frame).
  Vec3 CameraPosition(const Vec3& offset_b) const { return position_w + rotation_w_b * offset_b; }
};

/// Yaw psi_b of the body [rad], positive about z_b (ZYX decomposition of ^wR_b).
double BodyYaw(const Mat3& rotation_w_b);

}  // namespace swarmtrack::chameleon
