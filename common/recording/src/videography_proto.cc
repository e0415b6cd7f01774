#include "swarmtrack/recording/videography_proto.h"

#include <limits>

#include "swarmtrack/recording/wire_proto.h"

namespace swarmtrack::recording {
namespace {

void PutPoint(const Vec3& p, wire::PathPoint* out) {
  out->clear_position();
  for (int i = 0; i < 3; ++i) out->add_position(p(i));
}

bool GetPoint(const wire::PathPoint& in, const std::string& field, Vec3* out, std::string* why) {
  return GetFixed(in.position(), (field + ".position").c_str(), out, why);
}

template <typename Repeated, std::size_t N>
bool GetArray(const Repeated& in, const char* field, std::array<double, N>* out, std::string* why) {
  if (static_cast<std::size_t>(in.size()) != N) {
    *why = std::string(field) + ": " + std::to_string(in.size()) + " values, expected " + std::to_string(N);
    return false;
  }
  for (std::size_t i = 0; i < N; ++i) (*out)[i] = in.Get(static_cast<int>(i));
  return true;
}

bool Octet(std::uint32_t v, const char* field, std::uint8_t* out, std::string* why) {
  if (v > std::numeric_limits<std::uint8_t>::max()) {
    *why = std::string(field) + ": " + std::to_string(v) + " does not fit an octet";
    return false;
  }
  *out = static_cast<std::uint8_t>(v);
  return true;
}

}  // namespace

void ToProto(const protocol::ShotAssignmentPacket& in, wire::ShotAssignment* out) {
  ToProto(in.header, out->mutable_header());
  out->set_drones(in.drones);
  out->set_shots(in.shots);
  out->set_grid_dt_s(in.grid_dt_s);
  out->set_grid_size(in.grid_size);
  out->set_status(in.status);
  out->set_objective(in.objective);
  out->set_entry_count(in.entry_count);
  out->clear_entries();
  const std::size_t n = std::min<std::size_t>(in.entry_count, in.entries.size());
  for (std::size_t i = 0; i < n; ++i) {
    const protocol::AssignedShotEntry& e = in.entries[i];
    wire::AssignedShotEntry* o = out->add_entries();
    o->set_drone(e.drone);
    o->set_shot(e.shot);
    o->set_start_s(e.start_s);
    o->set_end_s(e.end_s);
    o->set_shot_cost(e.shot_cost);
    o->set_transition_cost(e.transition_cost);
    o->set_reference_first(e.reference_first);
    o->set_reference_count(e.reference_count);
    const std::size_t m = std::min<std::size_t>(e.reference_count, e.reference.size());
    for (std::size_t k = 0; k < m; ++k) PutPoint(e.reference[k], o->add_reference());
  }
}

void ToProto(const protocol::PredictedTrajectoryPacket& in, wire::PredictedTrajectory* out) {
  out->set_drone(in.header.sender);
  ToProto(in.header, out->mutable_header());
  out->set_step(in.step);
  out->set_dt_s(in.dt_s);
  out->clear_state();
  out->clear_input();
  for (double v : in.state) out->add_state(v);
  for (double v : in.input) out->add_input(v);
  out->set_mpc_status(in.mpc_status);
  out->set_mpc_iterations(in.mpc_iterations);
  out->set_solve_ms(in.solve_ms);
  out->set_solve_cpu_ms(in.solve_cpu_ms);
  out->set_point_count(in.point_count);
  out->clear_points();
  const std::size_t n = std::min<std::size_t>(in.point_count, in.points.size());
  for (std::size_t k = 0; k < n; ++k) PutPoint(in.points[k], out->add_points());
}

void ToProto(const protocol::FilmedTargetPacket& in, wire::FilmedTarget* out) {
  ToProto(in.header, out->mutable_header());
  out->set_step(in.step);
  out->set_sim_time_s(in.sim_time_s);
  out->clear_position();
  for (int i = 0; i < 3; ++i) out->add_position(in.position(i));
  out->set_heading_rad(in.heading_rad);
  out->set_speed_mps(in.speed_mps);
  out->set_yaw_rate_rad_s(in.yaw_rate_rad_s);
  out->set_stop(in.stop);
}

void ToProto(const protocol::TargetPredictionPacket& in, wire::TargetPrediction* out) {
  out->set_drone(in.header.sender);
  ToProto(in.header, out->mutable_header());
  out->set_step(in.step);
  out->set_sim_time_s(in.sim_time_s);
  out->clear_position();
  for (int i = 0; i < 3; ++i) out->add_position(in.position(i));
  out->set_heading_rad(in.heading_rad);
  out->set_speed_mps(in.speed_mps);
  out->set_yaw_rate_rad_s(in.yaw_rate_rad_s);
  out->set_stop(in.stop);
  out->set_point_count(in.point_count);
  out->clear_points();
  out->clear_headings();
  const std::size_t n = std::min<std::size_t>(in.point_count, in.points.size());
  for (std::size_t k = 0; k < n; ++k) {
    PutPoint(in.points[k], out->add_points());
    out->add_headings(in.headings[k]);
  }
}

namespace {

// Each message's decoding keeps the reason string its field helpers share; FromProto makes it the
// Error.
bool Decode(const wire::ShotAssignment& in, protocol::ShotAssignmentPacket* out, std::string* why) {
  *out = protocol::ShotAssignmentPacket();
  out->header = FromProto(in.header());
  out->drones = in.drones();
  out->shots = in.shots();
  out->grid_dt_s = in.grid_dt_s();
  out->grid_size = in.grid_size();
  out->objective = in.objective();
  if (!Octet(in.status(), "status", &out->status, why) ||
      !Octet(in.entry_count(), "entry_count", &out->entry_count, why)) {
    return false;
  }
  if (static_cast<std::size_t>(in.entries_size()) > out->entries.size() ||
      in.entries_size() != static_cast<int>(in.entry_count())) {
    *why = "entries: " + std::to_string(in.entries_size()) + " entries for entry_count " +
           std::to_string(in.entry_count()) + " (at most " + std::to_string(out->entries.size()) + ")";
    return false;
  }
  for (int i = 0; i < in.entries_size(); ++i) {
    const wire::AssignedShotEntry& e = in.entries(i);
    const std::string f = "entries[" + std::to_string(i) + "]";
    protocol::AssignedShotEntry& o = out->entries[static_cast<std::size_t>(i)];
    o.drone = e.drone();
    o.shot = e.shot();
    o.start_s = e.start_s();
    o.end_s = e.end_s();
    o.shot_cost = e.shot_cost();
    o.transition_cost = e.transition_cost();
    o.reference_first = e.reference_first();
    if (!Octet(e.reference_count(), (f + ".reference_count").c_str(), &o.reference_count, why)) return false;
    if (static_cast<std::size_t>(e.reference_size()) > o.reference.size() ||
        e.reference_size() != static_cast<int>(e.reference_count())) {
      *why = f + ".reference: " + std::to_string(e.reference_size()) + " points for reference_count " +
             std::to_string(e.reference_count()) + " (at most " + std::to_string(o.reference.size()) + ")";
      return false;
    }
    for (int k = 0; k < e.reference_size(); ++k) {
      if (!GetPoint(e.reference(k), f + ".reference[" + std::to_string(k) + "]",
                    &o.reference[static_cast<std::size_t>(k)], why)) {
        return false;
      }
    }
  }
  return true;
}

bool Decode(const wire::PredictedTrajectory& in, protocol::PredictedTrajectoryPacket* out, std::string* why) {
  *out = protocol::PredictedTrajectoryPacket();
  out->header = FromProto(in.header());
  if (in.drone() != in.header().sender()) {
    *why = "drone: " + std::to_string(in.drone()) + " but header.sender " + std::to_string(in.header().sender());
    return false;
  }
  out->step = in.step();
  out->dt_s = in.dt_s();
  if (!GetArray(in.state(), "state", &out->state, why) || !GetArray(in.input(), "input", &out->input, why) ||
      !Octet(in.mpc_status(), "mpc_status", &out->mpc_status, why) ||
      !Octet(in.point_count(), "point_count", &out->point_count, why)) {
    return false;
  }
  out->mpc_iterations = in.mpc_iterations();
  out->solve_ms = in.solve_ms();
  out->solve_cpu_ms = in.solve_cpu_ms();
  if (static_cast<std::size_t>(in.points_size()) > out->points.size() ||
      in.points_size() != static_cast<int>(in.point_count())) {
    *why = "points: " + std::to_string(in.points_size()) + " points for point_count " +
           std::to_string(in.point_count()) + " (at most " + std::to_string(out->points.size()) + ")";
    return false;
  }
  for (int k = 0; k < in.points_size(); ++k) {
    if (!GetPoint(in.points(k), "points[" + std::to_string(k) + "]", &out->points[static_cast<std::size_t>(k)], why))
      return false;
  }
  return true;
}

bool Decode(const wire::FilmedTarget& in, protocol::FilmedTargetPacket* out, std::string* why) {
  *out = protocol::FilmedTargetPacket();
  out->header = FromProto(in.header());
  out->step = in.step();
  out->sim_time_s = in.sim_time_s();
  if (!GetFixed(in.position(), "position", &out->position, why)) return false;
  out->heading_rad = in.heading_rad();
  out->speed_mps = in.speed_mps();
  out->yaw_rate_rad_s = in.yaw_rate_rad_s();
  out->stop = in.stop();
  return true;
}

bool Decode(const wire::TargetPrediction& in, protocol::TargetPredictionPacket* out, std::string* why) {
  *out = protocol::TargetPredictionPacket();
  out->header = FromProto(in.header());
  if (in.drone() != in.header().sender()) {
    *why = "drone: " + std::to_string(in.drone()) + " but header.sender " + std::to_string(in.header().sender());
    return false;
  }
  out->step = in.step();
  out->sim_time_s = in.sim_time_s();
  if (!GetFixed(in.position(), "position", &out->position, why) ||
      !Octet(in.point_count(), "point_count", &out->point_count, why)) {
    return false;
  }
  out->heading_rad = in.heading_rad();
  out->speed_mps = in.speed_mps();
  out->yaw_rate_rad_s = in.yaw_rate_rad_s();
  out->stop = in.stop();
  if (static_cast<std::size_t>(in.points_size()) > out->points.size() ||
      in.points_size() != static_cast<int>(in.point_count()) || in.headings_size() != in.points_size()) {
    *why = "points: " + std::to_string(in.points_size()) + " points and " + std::to_string(in.headings_size()) +
           " headings for point_count " + std::to_string(in.point_count()) + " (at most " +
           std::to_string(out->points.size()) + ")";
    return false;
  }
  for (int k = 0; k < in.points_size(); ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (!GetPoint(in.points(k), "points[" + std::to_string(k) + "]", &out->points[i], why)) return false;
    out->headings[i] = in.headings(k);
  }
  return true;
}

}  // namespace

core::Result<protocol::ShotAssignmentPacket> FromProto(const wire::ShotAssignment& in) {
  return Decoded<protocol::ShotAssignmentPacket>(in, Decode);
}
core::Result<protocol::PredictedTrajectoryPacket> FromProto(const wire::PredictedTrajectory& in) {
  return Decoded<protocol::PredictedTrajectoryPacket>(in, Decode);
}
core::Result<protocol::FilmedTargetPacket> FromProto(const wire::FilmedTarget& in) {
  return Decoded<protocol::FilmedTargetPacket>(in, Decode);
}
core::Result<protocol::TargetPredictionPacket> FromProto(const wire::TargetPrediction& in) {
  return Decoded<protocol::TargetPredictionPacket>(in, Decode);
}

}  // namespace swarmtrack::recording
