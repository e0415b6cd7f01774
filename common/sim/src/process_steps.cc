#include "swarmtrack/sim/process_steps.h"

#include "swarmtrack/core/check.h"
#include "swarmtrack/sim/simulation.h"

namespace swarmtrack::sim {

estimation::TargetEstimate EstimateFromPacket(const protocol::TargetEstimatePacket& p) {
  estimation::TargetEstimate e;
  e.valid = p.valid;
  e.stage = p.stage;
  e.position = p.position;
  e.velocity = p.velocity;
  e.covariance = p.covariance;
  return e;
}

SensingProcess::SensingProcess(const scenario::Scenario& scenario, std::uint64_t run_seed, VehicleId id)
    : camera_(scenario.camera),
      navigation_(scenario.navigation),
      id_(id),
      noise_(sensing::SensorNoiseStreams::ForVehicle(run_seed, id)) {}

SensingProcess::Output SensingProcess::Step(std::uint64_t k, std::int64_t stamp_ns,
                                            const control::MultirotorState& plant, const Vec2& target,
                                            const estimation::TargetEstimate& previous) {
  Output out;
  out.reading = sensing::Sense(camera_, navigation_, plant.position, plant.camera_yaw_rad, target, noise_);
  const sensing::SensorReading& r = out.reading;

  protocol::ObservationPacket& o = out.observation;
  o.header.sender = id_;
  o.header.sequence = ++observation_sequence_;
  o.header.stamp_ns = stamp_ns;
  o.step = k;
  o.target_visible = r.target_visible;
  o.bearing_rad = r.bearing_rad;
  o.yaw_rad = r.yaw_rad;
  o.gps_position = r.gps_position;

  protocol::VehicleStatePacket& s = out.state;
  s.header.sender = id_;
  s.header.sequence = ++state_sequence_;
  s.header.stamp_ns = stamp_ns;
  s.step = k;
  s.position = r.gps_position;
  s.velocity = plant.velocity;
  s.yaw_rad = r.yaw_rad;
  s.mode = previous.valid ? previous.stage : protocol::FlightMode::kPatrol;
  s.has_centre = previous.valid;
  if (previous.valid) s.orbit_centre = previous.position;
  return out;
}

ControlProcess::ControlProcess(const scenario::Scenario& scenario, std::uint64_t run_seed, VehicleId id,
                               double table_range_m, std::uint64_t timeout_steps)
    : controller_(id, run_seed, scenario.orbit, scenario.patrol), table_(id, table_range_m, timeout_steps) {}

void ControlProcess::Hear(const protocol::VehicleStatePacket& state, std::uint64_t k) { table_.Update(state, k); }

control::Setpoint ControlProcess::Compute(std::uint64_t k, const Vec3& gps, const estimation::TargetEstimate& estimate,
                                          double dt_s) {
  control::GuidanceInput in;
  in.position = gps.head<2>();
  in.has_estimate = estimate.valid;
  if (estimate.valid) {
    in.centre = estimate.position;
    in.centre_velocity = estimate.velocity;
  }
  scratch_.clear();
  for (const auto* s : table_.Current(gps, k)) scratch_.push_back({s->header.sender, s->position.head<2>()});
  return controller_.Compute(in, scratch_, dt_s);
}

WorldProcess::WorldProcess(const scenario::Scenario& scenario, std::uint64_t run_seed)
    : motion_(scenario.target),
      vehicle_(scenario.vehicle),
      dt_s_(scenario.dt_s),
      target_(target::Initial(scenario.target)),
      target_rng_(Rng::Stream(run_seed, StreamPurpose::kTargetMotion)) {
  for (const auto& p : InitialPlacement(scenario, run_seed)) {
    plants_.push_back(control::MultirotorState{p.position, Vec3::Zero(), p.camera_yaw_rad});
  }
  setpoints_.resize(plants_.size());
}

void WorldProcess::Command(std::size_t i, const control::Setpoint& setpoint) {
  SWARMTRACK_CHECK(i < plants_.size(), "WorldProcess::Command: no such vehicle");
  setpoints_[i] = setpoint;
}

void WorldProcess::Advance() {
  for (std::size_t i = 0; i < plants_.size(); ++i) {
    if (!setpoints_[i]) {  // never commanded: hold position, camera on the target
      control::Setpoint hold;
      hold.position = plants_[i].position;
      hold.velocity = Vec3::Zero();
      hold.look_at = target_.position;
      setpoints_[i] = hold;
    }
    plants_[i] = control::StepMultirotor(vehicle_, plants_[i], *setpoints_[i], dt_s_);
  }
  target_ = target::Advance(motion_, target_, dt_s_, target_rng_);
}

}  // namespace swarmtrack::sim
