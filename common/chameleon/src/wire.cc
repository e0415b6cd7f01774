#include "swarmtrack/chameleon/wire.h"

#include <cmath>

#include <Eigen/Eigenvalues>

namespace swarmtrack::chameleon {

std::string SetpointTopic(VehicleId vehicle) { return protocol::topic::ChameleonSetpoint(vehicle); }
std::string CameraTopic(VehicleId vehicle, std::size_t camera) {
  return protocol::topic::ChameleonCamera(vehicle, camera);
}

protocol::TargetEstimatePacket EncodeEstimate(VehicleId vehicle, std::uint32_t target, std::uint64_t step,
                                              double dt_s, const TargetEstimate& estimate, std::uint64_t sequence) {
  protocol::TargetEstimatePacket p;
  p.header.sender = vehicle;
  p.header.sequence = sequence;
  p.header.stamp_ns = static_cast<std::int64_t>(std::llround(static_cast<double>(step) * dt_s * 1e9));
  p.target = target;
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

core::Result<TargetReport> DecodeEstimate(const protocol::TargetEstimatePacket& p) {
  auto fail = [](const char* text) { return MakeError(ErrorCode::kInvalidInput, text); };
  TargetReport out;
  TargetReport* report = &out;
  if (!p.valid) return fail("no estimate");
  if (!p.position.allFinite()) return fail("position not finite");
  if (!p.covariance.allFinite()) return fail("covariance not finite");
  const Mat2 pp = 0.5 * (p.covariance.topLeftCorner<2, 2>() + p.covariance.topLeftCorner<2, 2>().transpose());
  const Eigen::SelfAdjointEigenSolver<Mat2> eig(pp, Eigen::EigenvaluesOnly);
  const double lo = eig.eigenvalues()(0), hi = eig.eigenvalues()(1);
  if (!(lo > 0.0 && hi < 1e8)) return fail("position covariance not positive definite within (0, 1e8) m^2");
  const Mat2 vv = 0.5 * (p.covariance.bottomRightCorner<2, 2>() + p.covariance.bottomRightCorner<2, 2>().transpose());
  const bool has_velocity = vv.diagonal().maxCoeff() < 0.5 * kVelocityVariance;
  if (has_velocity) {
    if (!p.velocity.allFinite()) return fail("velocity not finite");
    // The joint [p; v] covariance must be positive semi-definite for the prediction to stay one.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> all(0.5 * (p.covariance + p.covariance.transpose()),
                                                             Eigen::EigenvaluesOnly);
    if (all.eigenvalues()(0) < -1e-9 * (1.0 + hi)) return fail("covariance of [p; v] not positive semi-definite");
  }
  report->source = p.header.sender;
  report->target = p.target;
  report->step = p.step;
  report->stamp_ns = p.header.stamp_ns;
  report->position = p.position;
  report->position_covariance = pp;
  report->variance_m2 = hi;
  report->has_velocity = has_velocity;
  report->velocity = has_velocity ? p.velocity : Vec2::Zero();
  report->position_velocity_covariance = has_velocity ? Mat2(p.covariance.topRightCorner<2, 2>()) : Mat2::Zero();
  report->velocity_covariance = has_velocity ? vv : Mat2::Zero();
  return out;
}

}  // namespace swarmtrack::chameleon
