#pragma once
/// Ellipsoidal obstacles (§II-A: the MPC needs ellipsoids; the planner only ray intersections).
///
/// An ellipsoid is {p : |E(p)| <= 1} with E(p) = diag(1/a) R^T (p - c): centre c (world, m), semi-axes
/// a (body frame, m, > 0) and rotation R = world_from_body. E maps the ellipsoid onto the unit sphere
/// and is affine, so segments, rays and incidence are preserved: every test below is done on the
/// unit sphere in those "unit coordinates", which is also the obstacle frame of the paper's d_v.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "swarmtrack/core/types.h"

namespace swarmtrack::videography {

using Mat3 = Eigen::Matrix3d;

struct Ellipsoid {
  Vec3 centre = Vec3::Zero();        ///< world frame, m
  Vec3 semi_axes = Vec3::Ones();     ///< along the body axes, m; each in (0, 1e4]
  Mat3 rotation = Mat3::Identity();  ///< world_from_body, orthonormal with det +1

  /// An ellipsoid rotated by `yaw_rad` about the world z axis (the scenarios' obstacles).
  static Ellipsoid FromYaw(const Vec3& centre, const Vec3& semi_axes, double yaw_rad);

  /// False with the offending field named in `why` (non-finite, axes <= 0, rotation not a rotation).
  bool IsValid(std::string* why) const;

  /// The point in unit coordinates: diag(1/a) R^T (p - c).
  Vec3 ToUnitPoint(const Vec3& p_world) const;
  /// A displacement in unit coordinates: diag(1/a) R^T v.
  Vec3 ToUnitVector(const Vec3& v_world) const;

  /// |E(p)|^2: < 1 strictly inside, 1 on the surface, > 1 outside (dimensionless).
  double Level(const Vec3& p_world) const { return ToUnitPoint(p_world).squaredNorm(); }

  /// Euclidean distance from the point to the solid ellipsoid, m (0 inside).
  double DistanceOutside(const Vec3& p_world) const;

  /// Inside the ellipsoid or within `margin_m` (>= 0) of it (the Minkowski sum with a ball, exact:
  /// growing the semi-axes by the margin is not enough at the ends of elongated ellipsoids).
  bool Contains(const Vec3& p_world, double margin_m = 0.0) const;

  /// Smallest s >= 0 with origin + s * dir on the ellipsoid's surface or inside it, i.e. the
  /// distance (m, in units of |dir|) at which the ray first meets the solid ellipsoid; 0 when the
  /// origin is inside; nullopt when the ray misses. `dir` need not be unit (s scales with it).
  std::optional<double> RayHit(const Vec3& origin, const Vec3& dir) const;

  /// True when the closed segment [a, b] has a point in the closed solid ellipsoid.
  bool SegmentIntersects(const Vec3& a, const Vec3& b) const;
};

}  // namespace swarmtrack::videography
