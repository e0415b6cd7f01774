#include "swarmtrack/videography/wire.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace swarmtrack::videography {

namespace {
bool Fail(std::string* why, const std::string& text) {
  if (why != nullptr) *why = text;
  return false;
}
}  // namespace

namespace {

// The encoders keep the reason string of their checks; the public functions make it the Error.
bool EncodeAssignmentInto(const Plan& plan, int drones, std::size_t shots, std::uint64_t sequence,
                          protocol::ShotAssignmentPacket* out, std::string* why) {
  *out = protocol::ShotAssignmentPacket();
  if (plan.result.assignment.empty()) return Fail(why, "the plan has no assignment");
  if (drones < 1 || static_cast<std::uint32_t>(drones) > protocol::kMaxVideographyDrones)
    return Fail(why, "drones: " + std::to_string(drones) + " does not fit the message (1..16)");
  if (shots < 1 || shots > protocol::kMaxVideographyShots)
    return Fail(why, "shots: " + std::to_string(shots) + " does not fit the message (1..64)");
  if (plan.result.assignment.size() > protocol::kMaxAssignedShots)
    return Fail(why, std::to_string(plan.result.assignment.size()) + " assigned shots do not fit the message (32)");
  out->header = {protocol::kPlannerSender, sequence, 0};
  out->drones = static_cast<std::uint32_t>(drones);
  out->shots = static_cast<std::uint32_t>(shots);
  out->status = plan.result.status == AssignmentStatus::kOptimal ? 0 : 1;
  out->objective = plan.result.objective;
  std::size_t n = 0;
  for (int d = 0; d < drones; ++d) {
    const DroneSchedule s = ScheduleOf(plan, d);
    out->grid_dt_s = s.grid_dt_s;
    out->grid_size = static_cast<std::uint32_t>(s.grid_size);
    for (const ScheduledShot& l : s.shots) {
      if (l.reference.size() > protocol::kMaxReferencePoints) {
        return Fail(why, "shot " + std::to_string(l.shot + 1) + ": its reference window of " +
                             std::to_string(l.reference.size()) + " grid points does not fit the message (40)");
      }
      protocol::AssignedShotEntry& e = out->entries[n++];
      e.drone = static_cast<std::uint32_t>(d);
      e.shot = static_cast<std::uint32_t>(l.shot);
      e.start_s = l.start_s;
      e.end_s = l.end_s;
      e.shot_cost = l.shot_cost;
      e.transition_cost = l.transition_cost;
      e.reference_first = static_cast<std::uint32_t>(l.first);
      e.reference_count = static_cast<std::uint8_t>(l.reference.size());
      for (std::size_t k = 0; k < l.reference.size(); ++k) e.reference[k] = l.reference[k];
    }
  }
  out->entry_count = static_cast<std::uint8_t>(n);
  return true;
}

bool DecodeAssignmentInto(const protocol::ShotAssignmentPacket& p, int drones, std::size_t shots,
                          std::vector<DroneSchedule>* out, std::string* why) {
  out->clear();
  if (p.drones != static_cast<std::uint32_t>(drones))
    return Fail(why, "the assignment is for " + std::to_string(p.drones) + " drones, the scenario has " +
                         std::to_string(drones));
  if (p.shots != shots)
    return Fail(
        why, "the assignment is for " + std::to_string(p.shots) + " shots, the scenario has " + std::to_string(shots));
  for (int d = 0; d < drones; ++d) {
    DroneSchedule s;
    s.drone = d;
    s.grid_dt_s = p.grid_dt_s;
    s.grid_size = p.grid_size;
    out->push_back(s);
  }
  for (std::size_t i = 0; i < p.entry_count; ++i) {
    const protocol::AssignedShotEntry& e = p.entries[i];
    ScheduledShot l;
    l.shot = e.shot;
    l.start_s = e.start_s;
    l.end_s = e.end_s;
    l.shot_cost = e.shot_cost;
    l.transition_cost = e.transition_cost;
    l.first = e.reference_first;
    l.reference.assign(e.reference.begin(), e.reference.begin() + e.reference_count);
    (*out)[e.drone].shots.push_back(std::move(l));
  }
  for (const DroneSchedule& s : *out) {
    std::string w;
    if (!s.IsValid(shots, &w)) return Fail(why, "drone " + std::to_string(s.drone + 1) + ": " + w);
  }
  return true;
}

}  // namespace

core::Result<protocol::ShotAssignmentPacket> EncodeAssignment(const Plan& plan, int drones, std::size_t shots,
                                                              std::uint64_t sequence) {
  auto p = protocol::ShotAssignmentPacket();
  std::string why;
  if (!EncodeAssignmentInto(plan, drones, shots, sequence, &p, &why)) return MakeError(ErrorCode::kDoesNotFit, why);
  return p;
}

core::Result<std::vector<DroneSchedule>> DecodeAssignment(const protocol::ShotAssignmentPacket& p, int drones,
                                                          std::size_t shots) {
  std::vector<DroneSchedule> schedules;
  std::string why;
  if (!DecodeAssignmentInto(p, drones, shots, &schedules, &why)) return MakeError(ErrorCode::kDoesNotFit, why);
  return schedules;
}

protocol::PredictedTrajectoryPacket EncodeStep(int drone, const DroneStepOutput& o, bool solved, double dt_s,
                                               std::uint64_t sequence) {
  protocol::PredictedTrajectoryPacket p;
  p.header = {static_cast<VehicleId>(drone), sequence,
              static_cast<std::int64_t>(std::llround(static_cast<double>(o.step) * dt_s * 1e9))};
  p.step = o.step;
  p.dt_s = dt_s;
  for (std::size_t i = 0; i < 6; ++i) {
    p.state[i] = o.state[i];
    p.input[i] = o.input[i];
  }
  p.mpc_status = solved ? static_cast<std::uint8_t>(o.status) : protocol::kNoSolve;
  p.mpc_iterations = static_cast<std::uint32_t>(std::max(0, o.iterations));
  p.solve_ms = o.solve_ms;
  p.solve_cpu_ms = o.solve_cpu_ms;
  const std::size_t n = std::min(o.prediction.size(), protocol::kMaxPredictionPoints);
  p.point_count = static_cast<std::uint8_t>(n);
  for (std::size_t k = 0; k < n; ++k) p.points[k] = o.prediction[k];
  return p;
}

DroneStepOutput DecodeStep(const protocol::PredictedTrajectoryPacket& p, bool* solved) {
  DroneStepOutput o;
  o.step = p.step;
  for (std::size_t i = 0; i < 6; ++i) {
    o.state[i] = p.state[i];
    o.input[i] = p.input[i];
  }
  *solved = p.mpc_status != protocol::kNoSolve;
  o.status = *solved ? static_cast<MpcStatus>(p.mpc_status) : MpcStatus::kConverged;
  o.iterations = static_cast<int>(p.mpc_iterations);
  o.solve_ms = p.solve_ms;
  o.solve_cpu_ms = p.solve_cpu_ms;
  o.prediction.assign(p.points.begin(), p.points.begin() + p.point_count);
  return o;
}

PeerPrediction PredictionOf(const protocol::PredictedTrajectoryPacket& p) {
  PeerPrediction q;
  q.drone = static_cast<int>(p.header.sender);
  q.step = p.step;
  q.positions.assign(p.points.begin(), p.points.begin() + p.point_count);
  return q;
}

protocol::FilmedTargetPacket EncodeTarget(const TargetState& t, std::uint64_t step, bool stop, std::uint64_t sequence) {
  protocol::FilmedTargetPacket p;
  p.header = {protocol::kWorldSender, sequence, static_cast<std::int64_t>(std::llround(t.t_s * 1e9))};
  p.step = step;
  p.sim_time_s = t.t_s;
  p.position = t.position;
  p.heading_rad = t.heading_rad;
  p.speed_mps = t.speed_mps;
  p.yaw_rate_rad_s = t.yaw_rate_rad_s;
  p.stop = stop;
  return p;
}

TargetState DecodeTarget(const protocol::FilmedTargetPacket& p) {
  return {p.sim_time_s, p.position, p.heading_rad, p.speed_mps, p.yaw_rate_rad_s};
}

core::Result<protocol::TargetPredictionPacket> EncodePrediction(int drone, const TargetPrediction& t, bool stop,
                                                                std::uint64_t sequence) {
  auto result = protocol::TargetPredictionPacket();
  protocol::TargetPredictionPacket* out = &result;
  if (drone < 0 || static_cast<std::uint32_t>(drone) >= protocol::kMaxVideographyDrones)
    return MakeError(ErrorCode::kDoesNotFit, "drone " + std::to_string(drone) + " does not fit the message (0..15)");
  if (t.positions.size() != t.headings.size())
    return MakeError(ErrorCode::kDoesNotFit, "the prediction has " + std::to_string(t.positions.size()) +
                                                 " positions and " + std::to_string(t.headings.size()) + " headings");
  if (t.positions.size() > protocol::kMaxPredictionPoints)
    return MakeError(ErrorCode::kDoesNotFit,
                     "a horizon of " + std::to_string(t.positions.size()) + " does not fit the message (64)");
  const TargetState& m = t.measured;
  out->header = {static_cast<VehicleId>(drone), sequence, static_cast<std::int64_t>(std::llround(m.t_s * 1e9))};
  out->step = t.step;
  out->sim_time_s = m.t_s;
  out->position = m.position;
  out->heading_rad = m.heading_rad;
  out->speed_mps = m.speed_mps;
  out->yaw_rate_rad_s = m.yaw_rate_rad_s;
  out->stop = stop;
  if (stop) return result;
  out->point_count = static_cast<std::uint8_t>(t.positions.size());
  for (std::size_t k = 0; k < t.positions.size(); ++k) {
    out->points[k] = t.positions[k];
    out->headings[k] = t.headings[k];
  }
  return result;
}

TargetPrediction DecodePrediction(const protocol::TargetPredictionPacket& p, bool* stop) {
  TargetPrediction t;
  t.step = p.step;
  t.measured = {p.sim_time_s, p.position, p.heading_rad, p.speed_mps, p.yaw_rate_rad_s};
  t.positions.assign(p.points.begin(), p.points.begin() + p.point_count);
  t.headings.assign(p.headings.begin(), p.headings.begin() + p.point_count);
  if (stop != nullptr) *stop = p.stop;
  return t;
}

}  // namespace swarmtrack::videography
