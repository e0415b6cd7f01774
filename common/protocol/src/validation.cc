#include <cmath>
#include <sstream>

#include "swarmtrack/protocol/bounds.h"
#include "swarmtrack/protocol/packets.h"

namespace swarmtrack::protocol {
namespace {

using bounds::kMaxAbsCoordinateM;
using bounds::kMaxSpeedMps;

bool Fail(std::string* why, const std::string& message) {
  if (why != nullptr) *why = message;
  return false;
}

bool CheckHeader(const Header& h, std::string* why) {
  if (h.sender == kInvalidVehicle) return Fail(why, "header.sender is the invalid id");
  if (h.sequence == 0) return Fail(why, "header.sequence is 0 (sequences start at 1)");
  if (h.stamp_ns < 0) return Fail(why, "header.stamp_ns is negative");
  return true;
}

template <typename Derived>
bool CheckVector(const Eigen::MatrixBase<Derived>& v, double limit, const char* field, std::string* why) {
  if (!v.allFinite()) return Fail(why, std::string(field) + " is not finite");
  if (v.cwiseAbs().maxCoeff() > limit) {
    std::ostringstream s;
    s << field << " is out of range (|x| > " << limit << ")";
    return Fail(why, s.str());
  }
  return true;
}

bool CheckAngle(double v, double limit, const char* field, const char* range, std::string* why) {
  if (!std::isfinite(v) || std::abs(v) > limit) {
    return Fail(why, std::string(field) + " is not a finite angle in " + range);
  }
  return true;
}

bool CheckMode(FlightMode m, const char* field, std::string* why) {
  switch (m) {
    case FlightMode::kPatrol:
    case FlightMode::kApproach:
    case FlightMode::kTrack:
      return true;
  }
  return Fail(why, std::string(field) + " is not a known flight mode");
}

}  // namespace

bool IsValid(const ConsensusPacket& p, std::string* why) {
  if (!CheckHeader(p.header, why)) return false;
  switch (p.exchange) {
    case Exchange::kMeasurementWls:
    case Exchange::kFilter:
    case Exchange::kEstimateWls:
      break;
    default:
      return Fail(why, "exchange is not a known exchange");
  }
  if (!CheckVector(p.sender_position, kMaxAbsCoordinateM, "sender_position", why)) return false;
  if (p.mass_size == 0 || p.mass_size > kMaxConsensusMass) {
    return Fail(why, "mass_size " + std::to_string(p.mass_size) + " is outside [1, " +
                         std::to_string(kMaxConsensusMass) + "]");
  }
  for (std::size_t i = 0; i < p.mass_size; ++i) {
    if (!std::isfinite(p.mass[i])) return Fail(why, "mass[" + std::to_string(i) + "] is not finite");
  }
  if (p.send_mono_ns < 0) return Fail(why, "send_mono_ns is negative");
  return true;
}

bool IsValid(const VehicleStatePacket& p, std::string* why) {
  if (!CheckHeader(p.header, why)) return false;
  if (!CheckVector(p.position, kMaxAbsCoordinateM, "position", why)) return false;
  if (!CheckVector(p.velocity, kMaxSpeedMps, "velocity", why)) return false;
  if (!CheckAngle(p.yaw_rad, bounds::kMaxAbsHeadingRad, "yaw_rad", "[-pi, pi]", why)) return false;
  if (!CheckMode(p.mode, "mode", why)) return false;
  if (p.has_centre && !CheckVector(p.orbit_centre, kMaxAbsCoordinateM, "orbit_centre", why)) return false;
  return true;
}

bool IsValid(const ObservationPacket& p, std::string* why) {
  if (!CheckHeader(p.header, why)) return false;
  if (!CheckVector(p.gps_position, kMaxAbsCoordinateM, "gps_position", why)) return false;
  const bool gimbal = p.HasGimbal();
  if (gimbal) {
    // A gimbal gives all three joints.
    constexpr const char* kRange = "[-pi, pi] (a gimballed camera gives all three joints)";
    if (!CheckAngle(p.gimbal_yaw_rad, bounds::kMaxAbsGimbalJointRad, "gimbal_yaw_rad", kRange, why) ||
        !CheckAngle(p.gimbal_roll_rad, bounds::kMaxAbsGimbalJointRad, "gimbal_roll_rad", kRange, why) ||
        !CheckAngle(p.gimbal_pitch_rad, bounds::kMaxAbsGimbalJointRad, "gimbal_pitch_rad", kRange, why))
      return false;
  }
  // Without a gimbal the heading is the measurement (and the bearing when the target is seen);
  // a gimballed camera may leave either NaN, but what it gives must be in range.
  if ((!gimbal || !std::isnan(p.yaw_rad)) &&
      !CheckAngle(p.yaw_rad, bounds::kMaxAbsHeadingRad, "yaw_rad", "[-pi, pi]", why))
    return false;
  const bool bearing_required = p.target_visible && !gimbal;
  if ((bearing_required || !std::isnan(p.bearing_rad)) &&
      !CheckAngle(p.bearing_rad, bounds::kMaxAbsBearingRad, "bearing_rad",
                  bearing_required ? "[-pi/2, pi/2] although the target is visible" : "[-pi/2, pi/2]", why))
    return false;
  return true;
}

bool IsValid(const TargetEstimatePacket& p, std::string* why) {
  if (!CheckHeader(p.header, why)) return false;
  if (p.target >= kMaxTargets) return Fail(why, "target id " + std::to_string(p.target) + " >= " + std::to_string(kMaxTargets));
  if (!CheckMode(p.stage, "stage", why)) return false;
  if (!p.valid) return true;
  if (!CheckVector(p.position, kMaxAbsCoordinateM, "position", why)) return false;
  if (!CheckVector(p.velocity, kMaxSpeedMps, "velocity", why)) return false;
  if (!p.covariance.allFinite()) return Fail(why, "covariance is not finite");
  if ((p.covariance - p.covariance.transpose()).cwiseAbs().maxCoeff() >
      1e-6 * (1.0 + p.covariance.cwiseAbs().maxCoeff())) {
    return Fail(why, "covariance is not symmetric");
  }
  if ((p.covariance.diagonal().array() < 0.0).any()) return Fail(why, "covariance has a negative variance");
  return true;
}

}  // namespace swarmtrack::protocol
