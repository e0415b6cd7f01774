#pragma once
/// Shot specifications (Definition 1) and the viewpoint costs of §II-B.
///
/// Frames: world W (x east, y north, z up, m). Camera C: z along the optical axis, x right, y down
/// (the pinhole convention), so a point at camera coordinates (x, y, z) is seen at normalized image
/// coordinates (x/z, y/z); C_x, C_y are given in those coordinates (0, 0 = image centre).
/// ψ is the azimuth of the drone around the target relative to the target's heading ψ_t (0 = in
/// front, 90° = on its left), θ the elevation above the target's horizontal plane.
/// Norms ||w||_Q of the paper are applied by the callers (weights); the functions below return the
/// unweighted norms.

#include <string>
#include <vector>

#include "swarmtrack/core/types.h"
#include "swarmtrack/videography/ellipsoid.h"

namespace swarmtrack::videography {

/// S_i = (θ, ψ, ρ, C_x, C_y, t0, tf, τ).
struct Shot {
  double theta_rad = 0.0;  ///< elevation θ of the camera seen from the target, rad, in [-pi/2, pi/2]
  double psi_rad = 0.0;    ///< azimuth ψ relative to the target's heading, rad, in [-pi, pi]
  double rho_m = 5.0;      ///< desired camera-target distance ρ, m, in (0, 1000]
  double cx = 0.0;         ///< desired normalized image x of the target, in [-2, 2]
  double cy = 0.0;         ///< desired normalized image y of the target, in [-2, 2]
  double t0_s = 0.0;       ///< earliest start, s, >= 0
  double tf_s = 10.0;      ///< latest end, s, > t0
  double tau_s = 5.0;      ///< duration τ, s, in (0, tf - t0]

  /// False with the offending field named (e.g. "tau_s: must be in (0, tf_s - t0_s] = (0, 3] (got 4)").
  bool IsValid(std::string* why) const;
};

/// α = [cosθ cos(ψ+ψ_t), cosθ sin(ψ+ψ_t), sinθ]: unit direction from the target to the desired camera
/// position (§III-A); `target_heading_rad` is ψ_t.
Vec3 DesiredDirection(const Shot& shot, double target_heading_rad);

/// c_image = || r_d^c/|r_d^c| - r̂_ct^c || with r_d^c = (C_x, C_y, 1): `r_ct_camera` is the vector
/// camera -> target in the camera frame (any length > 0). Dimensionless, in [0, 2].
double CImage(const Vec3& r_ct_camera, double cx, double cy);

/// c_scale = | |r_ct| - ρ |, m.
double CScale(const Vec3& r_ct_world, double rho_m);

/// c_angle = || -r_ct/|r_ct| - α_d/|α_d| ||: `r_ct_world` camera -> target, `alpha_d` the desired
/// direction target -> camera (any length > 0). Dimensionless, in [0, 2].
double CAngle(const Vec3& r_ct_world, const Vec3& alpha_d);

/// The paper's d_v for one ellipsoidal obstacle, in the obstacle's unit coordinates (m / semi-axis).
struct OcclusionTerm {
  double d_v = 0.0;            ///< > 0: the target is inside the obstacle's occlusion cone by this much
  bool guarded = false;        ///< the guard failed (target nearer than the obstacle): cost 0
  bool camera_inside = false;  ///< the camera is inside the ellipsoid: d_v := 1 (no cone exists)
};
/// d_v = a·b / sqrt(|a|^4 - |a|^2) - sqrt(|b|^2 - (a·b)^2/|a|^2) with a = r_co^o, b = r_ct^o, evaluated
/// only when a·b/|a| > |a| - 1 (else `guarded`, d_v = 0).
OcclusionTerm OcclusionDv(const Vec3& camera_world, const Vec3& target_world, const Ellipsoid& obstacle);

/// c_occlusion = Σ_obstacles max(0, d_v)^2 (each obstacle a separate term, §II-B).
double COcclusion(const Vec3& camera_world, const Vec3& target_world, const std::vector<Ellipsoid>& obstacles);

}  // namespace swarmtrack::videography
