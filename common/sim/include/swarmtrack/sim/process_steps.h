#pragma once
/// The per-step logic of each process kind of the bearing-only swarm, with explicit state and no
/// I/O. `sim::Simulation` calls these classes for every vehicle in one process; each service in
/// `services/` reads its inputs from the transport, calls the same class and writes its outputs.
/// One copy of the logic means the in-process run and the distributed run cannot drift apart.
///
/// The estimator's step is `estimation::VehicleEstimator` (with `estimation::ConsensusRounds` for
/// the distributed round timing); these are the other three kinds.

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "swarmtrack/control/multirotor.h"
#include "swarmtrack/control/setpoint.h"
#include "swarmtrack/control/vehicle_controller.h"
#include "swarmtrack/estimation/vehicle_estimator.h"
#include "swarmtrack/protocol/neighbour_table.h"
#include "swarmtrack/protocol/packets.h"
#include "swarmtrack/scenario/scenario.h"
#include "swarmtrack/sensing/bearing_camera.h"
#include "swarmtrack/target/target_motion.h"

namespace swarmtrack::sim {

/// The estimate a target-estimate packet carries, as the step classes take it.
estimation::TargetEstimate EstimateFromPacket(const protocol::TargetEstimatePacket& p);

/// One vehicle's sensing process: the true state -> camera, magnetometer and GPS readings, the
/// observation for its own estimator and the state broadcast for its neighbours.
class SensingProcess {
 public:
  struct Output {
    sensing::SensorReading reading;
    protocol::ObservationPacket observation;  ///< to the vehicle's own estimator
    protocol::VehicleStatePacket state;       ///< broadcast to the neighbours
  };

  /// Noise streams of vehicle `id` for run seed `run_seed` (the same draws in every process).
  SensingProcess(const scenario::Scenario& scenario, std::uint64_t run_seed, VehicleId id);

  /// Step `k` at time `stamp_ns` (ns since the run's start): `plant` is the vehicle's true state
  /// (W, m, m/s, rad), `target` the target's true position (W, m). `previous` is the vehicle's
  /// own estimate after step k - 1 (invalid before its first one): the state broadcast carries
  /// its stage and centre, as the paper's vehicles announce the circle they fly.
  Output Step(std::uint64_t k, std::int64_t stamp_ns, const control::MultirotorState& plant, const Vec2& target,
              const estimation::TargetEstimate& previous);

  VehicleId id() const { return id_; }

 private:
  sensing::CameraParams camera_;
  sensing::NavigationParams navigation_;
  VehicleId id_;
  sensing::SensorNoiseStreams noise_;
  std::uint64_t observation_sequence_ = 0;
  std::uint64_t state_sequence_ = 0;
};

/// One vehicle's control process: the neighbours' state broadcasts heard so far and the own
/// estimate -> the guidance setpoint (patrol, approach, or the orbit with phase spacing).
class ControlProcess {
 public:
  /// `table_range_m` and `timeout_steps` are the neighbour table's C_r and forgetting time.
  ControlProcess(const scenario::Scenario& scenario, std::uint64_t run_seed, VehicleId id, double table_range_m,
                 std::uint64_t timeout_steps);

  /// A neighbour's state broadcast that the radio delivered at step `k` (the own one is ignored).
  void Hear(const protocol::VehicleStatePacket& state, std::uint64_t k);

  /// The setpoint of step `k` for a vehicle at GPS position `gps` (W, m) with estimate
  /// `estimate` (invalid: none yet), over a step of `dt_s` seconds.
  control::Setpoint Compute(std::uint64_t k, const Vec3& gps, const estimation::TargetEstimate& estimate, double dt_s);

  /// The neighbours heard within the timeout; the in-process run's estimators share it for their
  /// consensus degree, as each vehicle has one radio.
  const protocol::NeighbourTable& neighbours() const { return table_; }

 private:
  control::VehicleController controller_;
  protocol::NeighbourTable table_;
  std::vector<control::Neighbour> scratch_;
};

/// The world process's physics: the target's motion and every vehicle's multirotor plant.
class WorldProcess {
 public:
  /// The scenario's initial placement and target for run seed `run_seed`.
  WorldProcess(const scenario::Scenario& scenario, std::uint64_t run_seed);

  const target::TargetState& target() const { return target_; }
  const std::vector<control::MultirotorState>& plants() const { return plants_; }

  /// The setpoint vehicle `i` (< plants().size()) flies from the next Advance on, until another one comes.
  void Command(std::size_t i, const control::Setpoint& setpoint);

  /// Moves every plant one step under its last setpoint and the target one step along its motion
  /// model. A vehicle never commanded holds the position it had when first stepped.
  void Advance();

 private:
  target::MotionParams motion_;
  control::MultirotorParams vehicle_;
  double dt_s_;
  target::TargetState target_;
  Rng target_rng_;
  std::vector<control::MultirotorState> plants_;
  std::vector<std::optional<control::Setpoint>> setpoints_;
};

}  // namespace swarmtrack::sim
