#include "swarmtrack/sensing/bearing_camera.h"

#include <cmath>

namespace swarmtrack::sensing {
namespace {
bool Fail(std::string* why, const char* m) {
  if (why != nullptr) *why = m;
  return false;
}
}  // namespace

bool CameraParams::IsValid(std::string* why) const {
  if (!(eta_max_rad > 0.0) || eta_max_rad >= kPi / 2.0) return Fail(why, "camera.eta_max_deg must be in (0, 90)");
  if (!(range_max_m > 0.0) || !std::isfinite(range_max_m)) return Fail(why, "camera.range_max_m must be > 0");
  if (!(bearing_sigma_rad >= 0.0) || bearing_sigma_rad > 0.5) {
    return Fail(why, "camera.bearing_sigma_deg must be in [0, 28.6]");
  }
  return true;
}

bool NavigationParams::IsValid(std::string* why) const {
  if (!(yaw_sigma_rad >= 0.0) || yaw_sigma_rad > 0.5) return Fail(why, "navigation.yaw_sigma_deg must be in [0, 28.6]");
  if (!(gps_sigma_m >= 0.0) || gps_sigma_m > 100.0) return Fail(why, "navigation.gps_sigma_m must be in [0, 100]");
  return true;
}

SensorNoiseStreams SensorNoiseStreams::ForVehicle(std::uint64_t seed, VehicleId id) {
  return SensorNoiseStreams{Rng::Stream(seed, StreamPurpose::kBearingNoise, {id}),
                            Rng::Stream(seed, StreamPurpose::kYawNoise, {id}),
                            Rng::Stream(seed, StreamPurpose::kGpsNoise, {id})};
}

double TrueBearing(const Vec3& vehicle, double camera_yaw_rad, const Vec2& target) {
  const Vec2 d = target - vehicle.head<2>();
  return WrapPi(std::atan2(d.y(), d.x()) - camera_yaw_rad);
}

bool InFieldOfView(const CameraParams& camera, const Vec3& vehicle, double camera_yaw_rad, const Vec2& target) {
  const double range = (target - vehicle.head<2>()).norm();
  if (range > camera.range_max_m) return false;
  return std::abs(TrueBearing(vehicle, camera_yaw_rad, target)) <= camera.eta_max_rad;
}

SensorReading Sense(const CameraParams& camera, const NavigationParams& nav, const Vec3& vehicle_true,
                    double camera_yaw_true_rad, const Vec2& target_true, SensorNoiseStreams& noise) {
  const double bearing_noise = noise.bearing.Normal(0.0, camera.bearing_sigma_rad);
  const double yaw_noise = noise.yaw.Normal(0.0, nav.yaw_sigma_rad);
  const Vec3 gps_noise(noise.gps.Normal(0.0, nav.gps_sigma_m), noise.gps.Normal(0.0, nav.gps_sigma_m),
                       noise.gps.Normal(0.0, nav.gps_sigma_m));
  SensorReading r;
  r.yaw_rad = WrapPi(camera_yaw_true_rad + yaw_noise);
  r.gps_position = vehicle_true + gps_noise;
  r.target_visible = InFieldOfView(camera, vehicle_true, camera_yaw_true_rad, target_true);
  if (r.target_visible) r.bearing_rad = TrueBearing(vehicle_true, camera_yaw_true_rad, target_true) + bearing_noise;
  return r;
}

}  // namespace swarmtrack::sensing
