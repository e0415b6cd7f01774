#include "swarmtrack/estimation/vehicle_estimator.h"

#include <algorithm>
#include <cmath>

#include "swarmtrack/core/check.h"
#include "swarmtrack/estimation/information.h"

namespace swarmtrack::estimation {

using protocol::Exchange;
using protocol::FlightMode;

bool ParseEstimatorKind(const std::string& name, EstimatorKind* kind) {
  if (name == "static") {
    *kind = EstimatorKind::kStatic;
  } else if (name == "dynamic") {
    *kind = EstimatorKind::kDynamic;
  } else {
    return false;
  }
  return true;
}

std::string ToString(EstimatorKind kind) { return kind == EstimatorKind::kStatic ? "static" : "dynamic"; }

bool EstimatorParams::IsValid(std::string* why) const {
  auto fail = [why](const char* m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (wls_rounds < 1 || wls_rounds > 50) return fail("consensus.wls_rounds must be in [1, 50]");
  if (rounds_per_exchange < 1 || rounds_per_exchange > 50) return fail("consensus.rounds_per_exchange must be in [1, 50]");
  if (!measurement.IsValid(why)) return false;
  if (!kalman.IsValid(why)) return false;
  if (approach_steps < 0 || approach_steps > 100000) return fail("dkf.approach_steps must be in [0, 100000]");
  if (coast_steps < 0 || coast_steps > 100000) return fail("dkf.coast_steps must be in [0, 100000]");
  if (forget_after_steps < 0) return fail("measurement.forget_after_steps must be >= 0");
  if (!(dt_s > 0.0) || dt_s > 10.0) return fail("dt_s must be in (0, 10]");
  if (!(orbit_radius_m > 0.0)) return fail("orbit.radius_m must be > 0");
  if (!(los_sigma_rad > 0.0) || los_sigma_rad > 1.0) return fail("line-of-sight std must be in (0, 1] rad");
  if (!(min_measure_sigma_m > 0.0)) return fail("min_measure_sigma_m must be > 0");
  if (!(first_guess_sigma_m > 0.0)) return fail("first_guess_sigma_m must be > 0");
  return true;
}

namespace {
constexpr int kWlsPayloadSize = 5;  // [vech(I) (3); I m (2)]

ConsensusVector MeasurementPayload(const Vec2& m, double sigma_across, double sigma_along, const Vec2& los) {
  const Vec2 across(-los.y(), los.x());
  FixedInformation<2> info;
  info.matrix = across * across.transpose() / (sigma_across * sigma_across) +
                los * los.transpose() / (sigma_along * sigma_along);
  info.vector = info.matrix * m;
  ConsensusVector out(kWlsPayloadSize);
  info.PackInto(out);
  return out;
}
}  // namespace

VehicleEstimator::VehicleEstimator(VehicleId id, const EstimatorParams& params)
    : id_(id), params_(params), consensus_(id, params.scheme), filter_(params.kalman) {
  std::string why;
  SWARMTRACK_CHECK(params_.IsValid(&why), "invalid EstimatorParams (validate before constructing): " + why);
}

void VehicleEstimator::SetInitialCentre(const Vec2& centre) {
  has_centre_ = true;
  centre_ = centre;
  stage_ = FlightMode::kApproach;
  estimate_.valid = true;
  estimate_.stage = stage_;
  estimate_.position = centre;
  estimate_.velocity = Vec2::Zero();
}

int RoundsPerStep(const EstimatorParams& params) {
  return params.kind == EstimatorKind::kStatic ? params.wls_rounds : 3 * params.rounds_per_exchange;
}

int RoundInStep(const EstimatorParams& params, Exchange exchange, int round) {
  if (params.kind == EstimatorKind::kStatic) return round;  // one exchange, the WLS
  return static_cast<int>(exchange) * params.rounds_per_exchange + round;
}

int VehicleEstimator::rounds_per_step() const { return RoundsPerStep(params_); }

std::optional<Vec2> VehicleEstimator::Centre() const {
  if (stage_ == FlightMode::kTrack && filter_.initialized()) return Vec2(filter_.mean().head<2>());
  if (has_centre_) return centre_;
  return std::nullopt;
}

protocol::ConsensusPacket VehicleEstimator::BeginStep(std::uint64_t step, const sensing::SensorReading& reading,
                                                     std::uint16_t degree) {
  SWARMTRACK_CHECK(!in_step_, "BeginStep called before the previous step completed");
  in_step_ = true;
  step_ = step;
  degree_ = degree;
  gps_position_ = reading.gps_position;
  diagnostics_ = {};
  fused_measurement_.reset();
  exchange_index_ = 0;

  if (stage_ == FlightMode::kTrack) {
    filter_.Predict(params_.dt_s);
    if (!filter_.initialized()) {
      // Lost the target: fall back to the last centre and the static stage.
      stage_ = has_centre_ ? FlightMode::kApproach : FlightMode::kPatrol;
      approach_readings_ = 0;
    }
  }

  ConsensusVector payload = ConsensusVector::Zero(kWlsPayloadSize);
  if (reading.target_visible) {
    const Vec2 vehicle = reading.gps_position.head<2>();
    const std::optional<Vec2> centre = Centre();
    if (centre.has_value()) {
      CentreMeasurementParams mp = params_.measurement;
      if (params_.kind == EstimatorKind::kDynamic && mp.dynamic_saturation > 0.0) mp.saturation = mp.dynamic_saturation;
      const CentreMeasurement m = ComputeCentreMeasurement(mp, *centre, vehicle, reading.yaw_rad, reading.bearing_rad);
      const double lever = (*centre - vehicle).norm();
      const double sigma = std::max(std::min(mp.kappa, mp.saturation) * lever *
                                        params_.los_sigma_rad,
                                    params_.min_measure_sigma_m);
      payload = MeasurementPayload(m.measure, sigma, params_.measurement.along_los_ratio * sigma, m.line_of_sight);
      diagnostics_.saturated = m.saturated;
    } else {
      const Vec2 guess =
          PointOnLineOfSight(vehicle, reading.yaw_rad, reading.bearing_rad, params_.orbit_radius_m);
      payload = MeasurementPayload(guess, params_.first_guess_sigma_m, params_.first_guess_sigma_m, Vec2::UnitX());
    }
    diagnostics_.measured = true;
  }
  StartExchange(Exchange::kMeasurementWls, payload);
  return EmitPacket();
}

void VehicleEstimator::StartExchange(Exchange exchange, const ConsensusVector& value) {
  round_in_exchange_ = 0;
  rounds_this_exchange_ = params_.kind == EstimatorKind::kStatic ? params_.wls_rounds : params_.rounds_per_exchange;
  consensus_.Start(step_, exchange, value, degree_);
}

protocol::ConsensusPacket VehicleEstimator::EmitPacket() {
  protocol::ConsensusPacket p;
  p.header.sender = id_;
  p.header.sequence = ++sequence_;
  p.header.stamp_ns = static_cast<std::int64_t>(std::llround(static_cast<double>(step_) * params_.dt_s * 1e9));
  p.sender_position = gps_position_;
  consensus_.Emit(&p);
  return p;
}

std::optional<protocol::ConsensusPacket> VehicleEstimator::Advance(std::span<const protocol::ConsensusPacket> inbox) {
  SWARMTRACK_CHECK(in_step_, "Advance called outside a step");
  consensus_.Absorb(inbox);
  return AfterAbsorb();
}

std::optional<protocol::ConsensusPacket> VehicleEstimator::Advance(
    std::span<const protocol::ConsensusPacket* const> inbox) {
  SWARMTRACK_CHECK(in_step_, "Advance called outside a step");
  consensus_.Absorb(inbox);
  return AfterAbsorb();
}

std::optional<protocol::ConsensusPacket> VehicleEstimator::AfterAbsorb() {
  ++round_in_exchange_;
  if (round_in_exchange_ < rounds_this_exchange_) return EmitPacket();
  if (FinishExchange()) {
    FinishStep();
    return std::nullopt;
  }
  return EmitPacket();
}

bool VehicleEstimator::FinishExchange() {
  const ConsensusVector average = consensus_.Average();
  switch (consensus_.exchange()) {
    case Exchange::kMeasurementWls: {
      const auto moments = ToMoments<2>(FixedInformation<2>::Unpack(average), 1e-12);
      if (moments) {
        fused_measurement_ = Vec2(moments->mean);
        // The average information is 1/n of the WLS information; n is at least 1 + degree.
        fused_measurement_cov_ = Mat2(moments->covariance) / (1.0 + degree_);
        diagnostics_.fused_measurement = true;
      }
      if (params_.kind == EstimatorKind::kStatic) return true;
      // The fused WLS covariance carries the geometry (a single line of sight says little along
      // it); the floor keeps the filter from trusting z more than the loop's own noise.
      const Mat2 r = params_.kalman.measurement_sigma_m * params_.kalman.measurement_sigma_m * Mat2::Identity() +
                     fused_measurement_cov_;
      const bool use_measurement = stage_ == FlightMode::kTrack && fused_measurement_.has_value();
      StartExchange(Exchange::kFilter,
                    filter_.FilterPayload(use_measurement ? fused_measurement_ : std::nullopt, r));
      return false;
    }
    case Exchange::kFilter: {
      // A vehicle not yet tracking adopts the team's filter when the team has one (rendezvous
      // cases 1 and 3); otherwise it stays in the approaching stage.
      if (filter_.ApplyFilterAverage(average)) stage_ = FlightMode::kTrack;
      StartExchange(Exchange::kEstimateWls, filter_.EstimatePayload());
      return false;
    }
    case Exchange::kEstimateWls: {
      if (filter_.ApplyEstimateAverage(average)) {
        stage_ = FlightMode::kTrack;
      } else if (stage_ == FlightMode::kTrack) {
        stage_ = has_centre_ ? FlightMode::kApproach : FlightMode::kPatrol;
      }
      return true;
    }
  }
  return true;
}

void VehicleEstimator::FinishStep() {
  in_step_ = false;
  if (stage_ == FlightMode::kTrack) {
    steps_without_measurement_ = fused_measurement_.has_value() ? 0 : steps_without_measurement_ + 1;
    if (steps_without_measurement_ > params_.coast_steps) {
      centre_ = filter_.mean().head<2>();
      has_centre_ = true;
      filter_.Reset();
      stage_ = FlightMode::kApproach;
      approach_readings_ = 0;
    }
  }
  steps_unseen_ = fused_measurement_.has_value() ? 0 : steps_unseen_ + 1;
  if (params_.forget_after_steps > 0 && steps_unseen_ > params_.forget_after_steps && stage_ != FlightMode::kTrack) {
    has_centre_ = false;
    stage_ = FlightMode::kPatrol;
    approach_readings_ = 0;
  }
  if (stage_ != FlightMode::kTrack) {
    // Static WLS stage, eq. (4): p_hat_i(t+1) = m_i,ML(t).
    if (fused_measurement_.has_value()) {
      centre_ = *fused_measurement_;
      has_centre_ = true;
      if (approach_readings_ == 0) {
        approach_start_centre_ = centre_;
        approach_start_step_ = step_;
      }
      ++approach_readings_;
    }
    if (has_centre_) {
      stage_ = FlightMode::kApproach;
      if (params_.kind == EstimatorKind::kDynamic && approach_readings_ > params_.approach_steps &&
          fused_measurement_.has_value()) {
        Mat4 p0 = Mat4::Zero();
        p0.topLeftCorner<2, 2>() = std::pow(params_.kalman.initial_position_sigma_m, 2) * Mat2::Identity();
        p0.bottomRightCorner<2, 2>() = std::pow(params_.kalman.initial_velocity_sigma_mps, 2) * Mat2::Identity();
        // The static stage lags a moving target by a constant offset, so the drift of its centre
        // over the stage is a fair first velocity (zero would start the filter with a transient).
        Vec2 v0 = Vec2::Zero();
        if (step_ > approach_start_step_) {
          v0 = (centre_ - approach_start_centre_) / (static_cast<double>(step_ - approach_start_step_) * params_.dt_s);
        }
        Vec4 x0;
        x0 << centre_, v0;
        filter_.Initialize(x0, p0);
        stage_ = FlightMode::kTrack;
        steps_without_measurement_ = 0;
      }
    }
  }
  estimate_ = {};
  estimate_.stage = stage_;
  if (stage_ == FlightMode::kTrack) {
    centre_ = filter_.mean().head<2>();
    has_centre_ = true;
    estimate_.valid = true;
    estimate_.position = centre_;
    estimate_.velocity = filter_.mean().tail<2>();
    estimate_.covariance = filter_.covariance();
  } else if (has_centre_) {
    estimate_.valid = true;
    estimate_.position = centre_;
    estimate_.velocity = Vec2::Zero();
    estimate_.covariance = Mat4::Zero();
    estimate_.covariance.topLeftCorner<2, 2>() = fused_measurement_cov_;
  }
}

}  // namespace swarmtrack::estimation
