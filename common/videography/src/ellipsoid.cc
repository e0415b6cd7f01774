#include "swarmtrack/videography/ellipsoid.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace swarmtrack::videography {

Ellipsoid Ellipsoid::FromYaw(const Vec3& centre, const Vec3& semi_axes, double yaw_rad) {
  Ellipsoid e;
  e.centre = centre;
  e.semi_axes = semi_axes;
  e.rotation = Eigen::AngleAxisd(yaw_rad, Vec3::UnitZ()).toRotationMatrix();
  return e;
}

bool Ellipsoid::IsValid(std::string* why) const {
  std::ostringstream s;
  if (!centre.allFinite()) {
    s << "centre: must be finite";
  } else if (!semi_axes.allFinite() || semi_axes.minCoeff() <= 0.0 || semi_axes.maxCoeff() > 1e4) {
    s << "semi_axes: each must be in (0, 1e4] m (got " << semi_axes.transpose() << ")";
  } else if (!rotation.allFinite() || (rotation.transpose() * rotation - Mat3::Identity()).norm() > 1e-9 ||
             rotation.determinant() < 0.0) {
    s << "rotation: must be a rotation matrix (orthonormal, det +1)";
  } else {
    return true;
  }
  if (why != nullptr) *why = s.str();
  return false;
}

Vec3 Ellipsoid::ToUnitPoint(const Vec3& p_world) const { return ToUnitVector(p_world - centre); }

Vec3 Ellipsoid::ToUnitVector(const Vec3& v_world) const {
  return (rotation.transpose() * v_world).cwiseQuotient(semi_axes);
}

double Ellipsoid::DistanceOutside(const Vec3& p_world) const {
  const Vec3 y = (rotation.transpose() * (p_world - centre)).cwiseAbs();
  if (y.cwiseQuotient(semi_axes).squaredNorm() <= 1.0) return 0.0;
  // Closest point x_i = a_i^2 y_i / (a_i^2 + t) with t >= 0 the root of
  // g(t) = sum (a_i y_i / (a_i^2 + t))^2 - 1, which decreases from g(0) > 0; bisection is enough.
  const Vec3 a2 = semi_axes.cwiseProduct(semi_axes);
  auto g = [&](double t) {
    double sum = 0.0;
    for (int i = 0; i < 3; ++i) sum += std::pow(semi_axes[i] * y[i] / (a2[i] + t), 2);
    return sum - 1.0;
  };
  double lo = 0.0, hi = semi_axes.maxCoeff() * y.norm() + 1.0;
  while (g(hi) > 0.0) hi *= 2.0;
  for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (g(mid) > 0.0 ? lo : hi) = mid;
  }
  const double t = 0.5 * (lo + hi);
  const Vec3 x = (a2.array() * y.array() / (a2.array() + t)).matrix();
  return (y - x).norm();
}

bool Ellipsoid::Contains(const Vec3& p_world, double margin_m) const {
  if (Level(p_world) <= 1.0) return true;
  return margin_m > 0.0 && DistanceOutside(p_world) <= margin_m;
}

std::optional<double> Ellipsoid::RayHit(const Vec3& origin, const Vec3& dir) const {
  const Vec3 o = ToUnitPoint(origin);
  const Vec3 d = ToUnitVector(dir);
  const double c = o.squaredNorm() - 1.0;
  if (c <= 0.0) return 0.0;
  const double a = d.squaredNorm();
  if (a <= 0.0) return std::nullopt;
  const double b = o.dot(d);          // half of the linear coefficient
  if (b >= 0.0) return std::nullopt;  // moving away from the sphere (origin is outside)
  const double disc = b * b - a * c;
  if (disc < 0.0) return std::nullopt;
  // Entry root (-b - sqrt(disc)) / a, written as c / (-b + sqrt(disc)) to avoid cancellation.
  return c / (-b + std::sqrt(disc));
}

bool Ellipsoid::SegmentIntersects(const Vec3& a, const Vec3& b) const {
  const Vec3 p = ToUnitPoint(a);
  const Vec3 d = ToUnitPoint(b) - p;
  const double dd = d.squaredNorm();
  double s = 0.0;
  if (dd > 0.0) s = std::clamp(-p.dot(d) / dd, 0.0, 1.0);
  return (p + s * d).squaredNorm() <= 1.0;
}

}  // namespace swarmtrack::videography
