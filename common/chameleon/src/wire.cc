#include "swarmtrack/chameleon/wire.h"

#include <cmath>

namespace swarmtrack::chameleon {

std::string EstimateTopic(std::uint32_t target) {
  return "swarmtrack/chameleon/target_estimate/t" + std::to_string(target);
}
std::string SetpointTopic(VehicleId vehicle) { return "swarmtrack/chameleon/setpoint/v" + std::to_string(vehicle); }
std::string CameraTopic(VehicleId vehicle, std::size_t camera) {
  return "swarmtrack/chameleon/camera/v" + std::to_string(vehicle) + "/c" + std::to_string(camera);
}

protocol::TargetEstimatePacket EncodeEstimate(VehicleId vehicle, std::uint64_t step, double dt_s,
                                              const TargetEstimate& estimate, std::uint64_t sequence) {
  protocol::TargetEstimatePacket p;
  p.header.sender = vehicle;
  p.header.sequence = sequence;
  p.header.stamp_ns = static_cast<std::int64_t>(std::llround(static_cast<double>(step) * dt_s * 1e9));
  p.step = step;
  p.stage = protocol::FlightMode::kTrack;
  p.valid = estimate.valid();
  if (p.valid) {
    p.position = estimate.position.head<2>();
    p.velocity = Vec2::Zero();
    p.covariance = Eigen::Matrix4d::Zero();
    p.covariance(0, 0) = p.covariance(1, 1) = estimate.variance_m2;
    p.covariance(2, 2) = p.covariance(3, 3) = kVelocityVariance;
  }
  return p;
}

bool DecodeEstimate(const protocol::TargetEstimatePacket& p, std::uint32_t target, TargetReport* report,
                    std::string* why) {
  auto fail = [why](const char* text) {
    if (why != nullptr) *why = text;
    return false;
  };
  if (!p.valid) return fail("no estimate");
  if (!p.position.allFinite()) return fail("position not finite");
  const double s2 = p.covariance(0, 0);
  if (!(std::isfinite(s2) && s2 > 0.0 && s2 < 1e8)) return fail("position variance out of (0, 1e8) m^2");
  if (!(std::abs(p.covariance(1, 1) - s2) <= 1e-9 * s2)) return fail("position variance is not isotropic");
  report->source = p.header.sender;
  report->target = target;
  report->step = p.step;
  report->position = p.position;
  report->variance_m2 = s2;
  return true;
}

}  // namespace swarmtrack::chameleon
