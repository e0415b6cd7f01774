#pragma once
/// One vehicle's distributed Kalman filter on the target state x = [p; v] (§4), as hybrid consensus
/// on measurements and information (Battistelli, Chisci et al. 2015, "HCMCI").
///
/// Per step: Predict(), then one consensus on the filter payload [prior information; innovation
/// information], after which Y = avg(Y_prior) + omega * avg(dY) (and the same for y), then one
/// consensus on the estimate payload [Y; y] (the paper's WLS on the estimates, step 4). Averaging
/// information is a convex combination, which keeps every node's filter stable and consistent with
/// a single consensus round; omega scales the averaged innovations: omega = n recovers the
/// centralized filter on a complete graph when each node has its own measurement, omega = 1 is
/// right when every node's measurement is the same network-wide WLS (the paper's z_i = m_i,ML).

#include <optional>
#include <string>

#include <Eigen/Core>

#include "swarmtrack/core/types.h"
#include "swarmtrack/estimation/consensus.h"
#include "swarmtrack/estimation/information.h"

namespace swarmtrack::estimation {

struct KalmanParams {
  /// Std of the white acceleration noise of the constant-velocity model, m/s^2. The paper
  /// initialises it at 0.01 m/s^2; scenarios choose it (see the scenario files).
  double accel_sigma_mps2 = 1.0;
  /// Std of the noise of the position measurement z_i = m_i,ML, per axis, m.
  double measurement_sigma_m = 0.3;
  /// omega of the innovation term (see the class comment).
  double innovation_weight = 1.0;
  double initial_position_sigma_m = 2.0;
  double initial_velocity_sigma_mps = 4.0;
  /// The filter declares the target lost when the position std exceeds this, m.
  double lost_position_sigma_m = 30.0;
  bool IsValid(std::string* why) const;
};

/// Payload sizes in doubles: [vech(Y) (10); y (4); vech(dY) (10); dy (4)] and [vech(Y); y].
inline constexpr int kFilterPayloadSize = 28;
inline constexpr int kEstimatePayloadSize = 14;

class ConsensusKalmanFilter {
 public:
  explicit ConsensusKalmanFilter(const KalmanParams& params);

  bool initialized() const { return initialized_; }
  void Initialize(const Vec4& mean, const Mat4& covariance);
  void Reset() { initialized_ = false; }

  /// x <- F x, P <- F P F' + Q for the constant-velocity model over dt_s. No-op if uninitialized.
  void Predict(double dt_s);

  /// Filter payload for a position measurement z with covariance R (nullopt: no measurement).
  /// An uninitialized node contributes zero prior information.
  ConsensusVector FilterPayload(const std::optional<Vec2>& z, const Mat2& R) const;
  /// Applies the network average of filter payloads. Returns false (and stays or becomes
  /// uninitialized) when the fused information is not positive definite.
  bool ApplyFilterAverage(const ConsensusVector& average);

  ConsensusVector EstimatePayload() const;
  bool ApplyEstimateAverage(const ConsensusVector& average);

  const Vec4& mean() const { return mean_; }
  const Mat4& covariance() const { return covariance_; }
  const KalmanParams& params() const { return params_; }

  /// Transition and process-noise matrices of the model (exposed for tests).
  static Mat4 Transition(double dt_s);
  static Mat4 ProcessNoise(double dt_s, double accel_sigma_mps2);

 private:
  bool Adopt(const FixedInformation<4>& info);
  KalmanParams params_;
  bool initialized_ = false;
  Vec4 mean_ = Vec4::Zero();
  Mat4 covariance_ = Mat4::Identity();
};

}  // namespace swarmtrack::estimation
