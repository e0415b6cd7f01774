#pragma once
/// What one step of the in-process simulator exchanged, for recorders (swarmtrack record/simulate
/// --record): the wire messages the services would send, the radio links that delivered, and the
/// true world. Called inline from Simulation::Step(); references are valid during the call only.

#include <cstdint>

#include "swarmtrack/control/setpoint.h"
#include "swarmtrack/estimation/vehicle_estimator.h"
#include "swarmtrack/protocol/packets.h"
#include "swarmtrack/sensing/bearing_camera.h"
#include "swarmtrack/sim/radio.h"
#include "swarmtrack/target/target_motion.h"

namespace swarmtrack::sim {

class Simulation;

/// True state of one vehicle at the start of a step (before its plant moves).
struct VehicleTruthView {
  VehicleId id = kInvalidVehicle;
  Vec3 position = Vec3::Zero();  ///< W, m
  Vec3 velocity = Vec3::Zero();  ///< W, m/s
  double camera_yaw_rad = 0.0;   ///< W, rad
};

class StepObserver {
 public:
  virtual ~StepObserver() = default;
  /// Start of step `step` at simulation time `time_s`: the target's and vehicles' true states.
  virtual void OnStepBegin(std::uint64_t step, double time_s, const target::TargetState& target,
                           const std::vector<VehicleTruthView>& vehicles) = 0;
  /// Vehicle `id`'s sensor reading of this step (what its sensing process would publish).
  virtual void OnObservation(VehicleId id, const sensing::SensorReading& reading) = 0;
  /// A state broadcast and a consensus packet as sent.
  virtual void OnVehicleState(const protocol::VehicleStatePacket& packet) = 0;
  virtual void OnConsensus(const protocol::ConsensusPacket& packet) = 0;
  /// The radio delivered a packet of `channel` from `from` to `to` this step.
  virtual void OnDelivered(Channel channel, VehicleId from, VehicleId to) = 0;
  /// Vehicle `id`'s estimate after the step's consensus, and its guidance setpoint.
  virtual void OnEstimate(VehicleId id, const estimation::TargetEstimate& estimate) = 0;
  virtual void OnSetpoint(VehicleId id, const control::Setpoint& setpoint) = 0;
  /// End of the step: its row of the run's ErrorSeries has been appended.
  virtual void OnStepEnd(std::uint64_t step) = 0;
  /// After the last step (RunBatch calls it for the observed run): radio totals and counters.
  virtual void OnRunEnd(const Simulation& /*simulation*/) {}
};

}  // namespace swarmtrack::sim
