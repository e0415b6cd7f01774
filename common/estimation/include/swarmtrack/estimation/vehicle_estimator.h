#pragma once
/// One vehicle's consensus estimator: the per-step workflow of §3 (static) and §4 (dynamic).
///
/// Its only contact with other vehicles is ConsensusPacket: BeginStep() returns the first packet of
/// a step, and each Advance() consumes the packets heard in that round and returns the next packet
/// until the step is complete. The same object runs inside the in-process simulator and inside
/// the swarmtrack-estimator service, which is what makes the two agree number for number.
///
/// Static (§3): every step, m_i from eq. (2), `wls_rounds` rounds of WLS consensus, p_hat_i <- m_i,ML.
/// Dynamic (§4): approaching stage (static WLS) for `approach_steps` steps, then the 5-step
/// tracking loop: (1) m_i, (2) WLS on m_i -> z_i = m_i,ML, (3) filter exchange (HCMCI), (4) WLS on
/// the estimates, (5) the centre and its velocity are the fused estimate. Three packets per step.

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "swarmtrack/estimation/centre_measurement.h"
#include "swarmtrack/estimation/consensus.h"
#include "swarmtrack/estimation/consensus_kalman_filter.h"
#include "swarmtrack/protocol/packets.h"
#include "swarmtrack/sensing/bearing_camera.h"

namespace swarmtrack::estimation {

enum class EstimatorKind { kStatic, kDynamic };
bool ParseEstimatorKind(const std::string& name, EstimatorKind* kind);
std::string ToString(EstimatorKind kind);

struct EstimatorParams {
  EstimatorKind kind = EstimatorKind::kDynamic;
  ConsensusScheme scheme = ConsensusScheme::kRatio;
  /// Static algorithm: WLS rounds per step (the paper's budget is 3 messages per step).
  int wls_rounds = 3;
  /// Dynamic algorithm: rounds of each of its three exchanges.
  int rounds_per_exchange = 1;
  CentreMeasurementParams measurement;
  KalmanParams kalman;
  /// Length of the approaching stage: steps with a fused measurement (the paper's "predefined
  /// number of sensor readings") before the filter starts.
  int approach_steps = 20;
  /// Tracking steps without any fused measurement before the vehicle falls back to the static
  /// stage: a filter coasting on its velocity estimate would carry the orbit away from a target it
  /// no longer sees, while a fixed centre lets the rotation sweep the FOV over it (Corollary 1).
  int coast_steps = 20;
  /// Steps without any fused measurement after which a vehicle forgets its centre and resumes the
  /// patrol (0 = never): a team orbiting a wrong centre, or a target that left, would otherwise
  /// hold the circle for ever (rendezvous).
  int forget_after_steps = 0;
  double dt_s = 0.05;
  /// Orbit radius r, m: first centre guess on the line of sight of a vehicle that has none.
  double orbit_radius_m = 15.0;
  /// Std of the heading of the line of sight (bearing and magnetometer combined), rad; sets the
  /// WLS weight of m_i: sigma_m = max(Lambda * rho * sigma_los, min_measure_sigma_m), rho the
  /// distance from the vehicle to its centre.
  double los_sigma_rad = DegToRad(1.118);
  double min_measure_sigma_m = 0.05;
  /// Std of a first guess on the line of sight (its range is unknown within R_max), m.
  double first_guess_sigma_m = 15.0;
  bool IsValid(std::string* why) const;
};

/// Consensus rounds (packets) of one step: `wls_rounds` (static), 3 exchanges of
/// `rounds_per_exchange` (dynamic). The same for every vehicle of a scenario.
int RoundsPerStep(const EstimatorParams& params);
/// The 0-based index within its step of the round a packet of `exchange`, round `round` of it, belongs
/// to (exchanges in their order, each of RoundsPerStep / exchanges rounds): the round whose radio hop
/// carries it (radio::HopSchedule).
int RoundInStep(const EstimatorParams& params, protocol::Exchange exchange, int round);

/// What a vehicle believes about the target after a step.
struct TargetEstimate {
  bool valid = false;
  protocol::FlightMode stage = protocol::FlightMode::kPatrol;
  Vec2 position = Vec2::Constant(kNaN);  ///< p_hat_i, the orbit centre, W, m
  Vec2 velocity = Vec2::Zero();          ///< W, m/s (zero in the static stage)
  Mat4 covariance = Mat4::Constant(kNaN);
};

/// Per-step diagnostics.
struct StepDiagnostics {
  bool measured = false;        ///< produced a centre measurement this step
  bool saturated = false;       ///< eq. (3) saturation was active
  bool fused_measurement = false;  ///< WLS gave a valid z this step
};

class VehicleEstimator {
 public:
  VehicleEstimator(VehicleId id, const EstimatorParams& params);

  /// Seeds the orbit centre (e.g. the initial circle of §6.1); the vehicle starts approaching.
  void SetInitialCentre(const Vec2& centre);

  /// Starts step `step` with this step's sensor reading; `degree` is the number of neighbours the
  /// vehicle believes hear it. Returns the first packet to broadcast.
  protocol::ConsensusPacket BeginStep(std::uint64_t step, const sensing::SensorReading& reading,
                                      std::uint16_t degree);

  /// Consumes the packets heard this round. Returns the next packet, or nullopt when the step is
  /// complete (estimate() then holds the step's result).
  std::optional<protocol::ConsensusPacket> Advance(std::span<const protocol::ConsensusPacket> inbox);
  std::optional<protocol::ConsensusPacket> Advance(std::span<const protocol::ConsensusPacket* const> inbox);

  /// Packets per step (the same for every vehicle of a scenario).
  int rounds_per_step() const;
  bool step_complete() const { return !in_step_; }

  const TargetEstimate& estimate() const { return estimate_; }
  const StepDiagnostics& diagnostics() const { return diagnostics_; }
  const ConsensusCounters& counters() const { return consensus_.counters(); }
  VehicleId id() const { return id_; }
  const EstimatorParams& params() const { return params_; }

 private:
  protocol::ConsensusPacket EmitPacket();
  std::optional<protocol::ConsensusPacket> AfterAbsorb();
  void StartExchange(protocol::Exchange exchange, const ConsensusVector& value);
  bool FinishExchange();  // returns true when the step is complete
  void FinishStep();
  std::optional<Vec2> Centre() const;

  VehicleId id_;
  EstimatorParams params_;
  ConsensusNode consensus_;
  ConsensusKalmanFilter filter_;

  // Explicit state carried between steps.
  bool has_centre_ = false;
  Vec2 centre_ = Vec2::Zero();
  int approach_readings_ = 0;
  /// Centre and step when the current run of approach readings started (filter's initial velocity).
  Vec2 approach_start_centre_ = Vec2::Zero();
  std::uint64_t approach_start_step_ = 0;
  int steps_without_measurement_ = 0;
  int steps_unseen_ = 0;
  protocol::FlightMode stage_ = protocol::FlightMode::kPatrol;
  TargetEstimate estimate_;
  std::uint64_t sequence_ = 0;

  // Per-step scratch.
  bool in_step_ = false;
  std::uint64_t step_ = 0;
  std::uint16_t degree_ = 0;
  int round_in_exchange_ = 0;
  int rounds_this_exchange_ = 1;
  int exchange_index_ = 0;
  Vec3 gps_position_ = Vec3::Zero();
  std::optional<Vec2> fused_measurement_;
  Mat2 fused_measurement_cov_ = Mat2::Identity();
  StepDiagnostics diagnostics_;
};

}  // namespace swarmtrack::estimation
