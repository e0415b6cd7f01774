#pragma once
/// Sensing models of the bearing-only tracking paper (§2, §6): a downward camera with a limited
/// field of view that measures the bearing eta of the target, a magnetometer for the camera
/// heading, and GPS for the vehicle position.

#include <string>

#include "swarmtrack/core/random.h"
#include "swarmtrack/core/types.h"

namespace swarmtrack::sensing {

struct CameraParams {
  double eta_max_rad = DegToRad(30.0);      ///< half aperture of the FOV, rad (|eta| <= eta_max)
  double range_max_m = 30.0;                ///< R_max: horizontal distance limit of the FOV, m
  double bearing_sigma_rad = DegToRad(1.0); ///< std of the bearing noise, rad
  bool IsValid(std::string* why) const;
};

struct NavigationParams {
  double yaw_sigma_rad = DegToRad(0.5);  ///< magnetometer std, rad
  double gps_sigma_m = 0.02;             ///< GPS std per axis, m
  bool IsValid(std::string* why) const;
};

/// The three noise streams of one vehicle. Each is drawn exactly once per step whether or not the
/// target is seen, so that the streams stay aligned between the simulator and the services.
struct SensorNoiseStreams {
  Rng bearing;
  Rng yaw;
  Rng gps;
  /// Streams of vehicle `id` for run seed `seed`.
  static SensorNoiseStreams ForVehicle(std::uint64_t seed, VehicleId id);
};

/// One step of sensor output.
struct SensorReading {
  bool target_visible = false;
  double bearing_rad = kNaN;  ///< eta, camera frame, CCW positive; NaN when not visible
  double yaw_rad = kNaN;      ///< measured camera heading in W
  Vec3 gps_position = Vec3::Constant(kNaN);
};

/// True bearing of `target` seen from `vehicle` with camera axis heading `camera_yaw_rad`:
/// eta = wrap(atan2(target - vehicle) - yaw), CCW positive (right-hand rule about z up).
double TrueBearing(const Vec3& vehicle, double camera_yaw_rad, const Vec2& target);

/// FOV test of §3.1: horizontal distance <= R_max and |eta| <= eta_max.
bool InFieldOfView(const CameraParams& camera, const Vec3& vehicle, double camera_yaw_rad, const Vec2& target);

/// Simulates the camera, magnetometer and GPS of one vehicle at one step.
SensorReading Sense(const CameraParams& camera, const NavigationParams& nav, const Vec3& vehicle_true,
                    double camera_yaw_true_rad, const Vec2& target_true, SensorNoiseStreams& noise);

}  // namespace swarmtrack::sensing
