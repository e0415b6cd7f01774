#include "swarmtrack/estimation/consensus_kalman_filter.h"

#include <cmath>

#include <Eigen/LU>

namespace swarmtrack::estimation {

bool KalmanParams::IsValid(std::string* why) const {
  auto fail = [why](const char* m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!(accel_sigma_mps2 > 0.0) || !std::isfinite(accel_sigma_mps2)) return fail("dkf.accel_sigma_mps2 must be > 0");
  if (!(measurement_sigma_m > 0.0) || !std::isfinite(measurement_sigma_m)) {
    return fail("dkf.measurement_sigma_m must be > 0");
  }
  if (!(innovation_weight > 0.0) || innovation_weight > 1000.0) return fail("dkf.innovation_weight must be in (0, 1000]");
  if (!(initial_position_sigma_m > 0.0)) return fail("dkf.initial_position_sigma_m must be > 0");
  if (!(initial_velocity_sigma_mps > 0.0)) return fail("dkf.initial_velocity_sigma_mps must be > 0");
  if (!(lost_position_sigma_m > 0.0)) return fail("dkf.lost_position_sigma_m must be > 0");
  return true;
}

ConsensusKalmanFilter::ConsensusKalmanFilter(const KalmanParams& params) : params_(params) {}

void ConsensusKalmanFilter::Initialize(const Vec4& mean, const Mat4& covariance) {
  mean_ = mean;
  covariance_ = covariance;
  initialized_ = true;
}

Mat4 ConsensusKalmanFilter::Transition(double dt_s) {
  Mat4 f = Mat4::Identity();
  f.topRightCorner<2, 2>() = dt_s * Mat2::Identity();
  return f;
}

Mat4 ConsensusKalmanFilter::ProcessNoise(double dt_s, double accel_sigma_mps2) {
  // Continuous white-noise acceleration of intensity sigma^2, integrated exactly over dt.
  const double q = accel_sigma_mps2 * accel_sigma_mps2;
  Mat4 m = Mat4::Zero();
  m.topLeftCorner<2, 2>() = q * dt_s * dt_s * dt_s / 3.0 * Mat2::Identity();
  m.topRightCorner<2, 2>() = q * dt_s * dt_s / 2.0 * Mat2::Identity();
  m.bottomLeftCorner<2, 2>() = q * dt_s * dt_s / 2.0 * Mat2::Identity();
  m.bottomRightCorner<2, 2>() = q * dt_s * Mat2::Identity();
  return m;
}

void ConsensusKalmanFilter::Predict(double dt_s) {
  if (!initialized_) return;
  const Mat4 f = Transition(dt_s);
  mean_ = f * mean_;
  covariance_ = f * covariance_ * f.transpose() + ProcessNoise(dt_s, params_.accel_sigma_mps2);
  if (std::sqrt(0.5 * covariance_.topLeftCorner<2, 2>().trace()) > params_.lost_position_sigma_m) initialized_ = false;
}

ConsensusVector ConsensusKalmanFilter::FilterPayload(const std::optional<Vec2>& z, const Mat2& R) const {
  ConsensusVector out = ConsensusVector::Zero(kFilterPayloadSize);
  if (initialized_) {
    FixedInformation<4> prior;
    prior.matrix = covariance_.inverse();
    prior.vector = prior.matrix * mean_;
    auto head = out.head(kEstimatePayloadSize);
    prior.PackInto(head);
  }
  if (z.has_value()) {
    FixedInformation<4> innovation;
    const Mat2 r_inv = R.inverse();
    innovation.matrix.topLeftCorner<2, 2>() = r_inv;
    innovation.vector.head<2>() = r_inv * *z;
    auto tail = out.tail(kEstimatePayloadSize);
    innovation.PackInto(tail);
  }
  return out;
}

bool ConsensusKalmanFilter::Adopt(const FixedInformation<4>& info) {
  const auto moments = ToMoments<4>(info);
  if (!moments) {
    initialized_ = false;
    return false;
  }
  mean_ = moments->mean;
  covariance_ = moments->covariance;
  initialized_ = true;
  return true;
}

bool ConsensusKalmanFilter::ApplyFilterAverage(const ConsensusVector& average) {
  auto prior = FixedInformation<4>::Unpack(average.head(kEstimatePayloadSize));
  const auto innovation = FixedInformation<4>::Unpack(average.tail(kEstimatePayloadSize));
  prior.matrix += params_.innovation_weight * innovation.matrix;
  prior.vector += params_.innovation_weight * innovation.vector;
  return Adopt(prior);
}

ConsensusVector ConsensusKalmanFilter::EstimatePayload() const {
  ConsensusVector out = ConsensusVector::Zero(kEstimatePayloadSize);
  if (!initialized_) return out;
  FixedInformation<4> info;
  info.matrix = covariance_.inverse();
  info.vector = info.matrix * mean_;
  info.PackInto(out);
  return out;
}

bool ConsensusKalmanFilter::ApplyEstimateAverage(const ConsensusVector& average) {
  return Adopt(FixedInformation<4>::Unpack(average));
}

}  // namespace swarmtrack::estimation
