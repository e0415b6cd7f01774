#pragma once
/// Basic value types shared by every swarmtrack component.

#include <Eigen/Core>
#include <cstdint>
#include <limits>

namespace swarmtrack {

/// Vehicle identifier, 0-based and dense within one scenario.
using VehicleId = std::uint32_t;
inline constexpr VehicleId kInvalidVehicle = std::numeric_limits<VehicleId>::max();

/// Planar vector in the world frame W (x east, y north), metres unless stated.
using Vec2 = Eigen::Vector2d;
/// 3D vector in the world frame W (z up), metres unless stated.
using Vec3 = Eigen::Vector3d;
using Mat2 = Eigen::Matrix2d;
using Vec4 = Eigen::Vector4d;
using Mat4 = Eigen::Matrix4d;

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

constexpr double DegToRad(double deg) { return deg * kPi / 180.0; }
constexpr double RadToDeg(double rad) { return rad * 180.0 / kPi; }

/// Wraps an angle to [-pi, pi).
double WrapPi(double angle_rad);

/// True when every coefficient is finite (no NaN, no inf).
template <typename Derived>
bool AllFinite(const Eigen::MatrixBase<Derived>& m) {
  return m.allFinite();
}

}  // namespace swarmtrack
