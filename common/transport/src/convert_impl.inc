// Conversion between the neutral structs and one vendor's generated IDL types, written once for
// both vendors. The including file defines, before including this:
//   ST_F(obj, field)  an lvalue of the field (Fast DDS: obj.field(); Cyclone: obj.field)
//   ST_T(Name)        the generated type of IDL struct swarmtrack::msg::Name
// and includes convert_decl.inc inside its namespace.
//
// ToWire fails (false + why) on what the wire cannot carry (mass_size > 32, too many truth
// entries); FromWire fails on malformed input: out-of-range sizes and enumerations, and a key
// (`vehicle`) that disagrees with header.sender where the two must be equal.

namespace {

template <typename Arr, typename Vec>
void PutVec(Arr& arr, const Vec& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i) arr[static_cast<std::size_t>(i)] = v(i);
}
template <typename Arr, typename Vec>
void GetVec(const Arr& arr, Vec& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i) v(i) = arr[static_cast<std::size_t>(i)];
}

template <typename W>
void PutHeader(const protocol::Header& h, W& w) {
  ST_F(w, sender) = h.sender;
  ST_F(w, sequence) = h.sequence;
  ST_F(w, stamp_ns) = h.stamp_ns;
}
template <typename W>
void GetHeader(const W& w, protocol::Header& h) {
  h.sender = ST_F(w, sender);
  h.sequence = ST_F(w, sequence);
  h.stamp_ns = ST_F(w, stamp_ns);
}

bool Fail(std::string* why, const std::string& text) {
  if (why != nullptr) *why = text;
  return false;
}

bool CheckKey(std::uint32_t vehicle, VehicleId sender, const char* type, std::string* why) {
  if (vehicle != sender) {
    return Fail(why, std::string(type) + ": key vehicle " + std::to_string(vehicle) +
                         " != header.sender " + std::to_string(sender));
  }
  return true;
}

}  // namespace

// ---- VehicleState -------------------------------------------------------------------------------
bool ToWire(const protocol::VehicleStatePacket& in, ST_T(VehicleState)& out, std::string* /*why*/) {
  ST_F(out, vehicle) = in.header.sender;
  PutHeader(in.header, ST_F(out, header));
  ST_F(out, step) = in.step;
  PutVec(ST_F(out, position), in.position);
  PutVec(ST_F(out, velocity), in.velocity);
  ST_F(out, yaw_rad) = in.yaw_rad;
  ST_F(out, mode) = static_cast<std::uint8_t>(in.mode);
  ST_F(out, has_centre) = in.has_centre;
  PutVec(ST_F(out, orbit_centre), in.orbit_centre);
  return true;
}
bool FromWire(const ST_T(VehicleState)& in, protocol::VehicleStatePacket& out, std::string* why) {
  GetHeader(ST_F(in, header), out.header);
  if (!CheckKey(ST_F(in, vehicle), out.header.sender, "VehicleState", why)) return false;
  if (ST_F(in, mode) > 2) return Fail(why, "VehicleState: mode out of range");
  out.step = ST_F(in, step);
  GetVec(ST_F(in, position), out.position);
  GetVec(ST_F(in, velocity), out.velocity);
  out.yaw_rad = ST_F(in, yaw_rad);
  out.mode = static_cast<protocol::FlightMode>(ST_F(in, mode));
  out.has_centre = ST_F(in, has_centre);
  GetVec(ST_F(in, orbit_centre), out.orbit_centre);
  return true;
}

// ---- Observation ----------------------------------------------------------------------------------
bool ToWire(const protocol::ObservationPacket& in, ST_T(Observation)& out, std::string* /*why*/) {
  ST_F(out, vehicle) = in.header.sender;
  PutHeader(in.header, ST_F(out, header));
  ST_F(out, step) = in.step;
  ST_F(out, target_visible) = in.target_visible;
  ST_F(out, bearing_rad) = in.bearing_rad;
  ST_F(out, yaw_rad) = in.yaw_rad;
  PutVec(ST_F(out, gps_position), in.gps_position);
  ST_F(out, gimbal_yaw_rad) = in.gimbal_yaw_rad;
  ST_F(out, gimbal_roll_rad) = in.gimbal_roll_rad;
  ST_F(out, gimbal_pitch_rad) = in.gimbal_pitch_rad;
  return true;
}
bool FromWire(const ST_T(Observation)& in, protocol::ObservationPacket& out, std::string* why) {
  GetHeader(ST_F(in, header), out.header);
  if (!CheckKey(ST_F(in, vehicle), out.header.sender, "Observation", why)) return false;
  out.step = ST_F(in, step);
  out.target_visible = ST_F(in, target_visible);
  out.bearing_rad = ST_F(in, bearing_rad);
  out.yaw_rad = ST_F(in, yaw_rad);
  GetVec(ST_F(in, gps_position), out.gps_position);
  out.gimbal_yaw_rad = ST_F(in, gimbal_yaw_rad);
  out.gimbal_roll_rad = ST_F(in, gimbal_roll_rad);
  out.gimbal_pitch_rad = ST_F(in, gimbal_pitch_rad);
  return true;
}

// ---- Consensus ------------------------------------------------------------------------------------
bool ToWire(const protocol::ConsensusPacket& in, ST_T(Consensus)& out, std::string* why) {
  if (in.mass_size > protocol::kMaxConsensusMass) return Fail(why, "Consensus: mass_size > 32");
  ST_F(out, vehicle) = in.header.sender;
  PutHeader(in.header, ST_F(out, header));
  ST_F(out, step) = in.step;
  ST_F(out, exchange) = static_cast<std::uint8_t>(in.exchange);
  ST_F(out, round) = in.round;
  PutVec(ST_F(out, sender_position), in.sender_position);
  ST_F(out, degree) = in.degree;
  ST_F(out, mass_size) = in.mass_size;
  for (std::size_t i = 0; i < protocol::kMaxConsensusMass; ++i) {
    ST_F(out, mass)[i] = i < in.mass_size ? in.mass[i] : 0.0;
  }
  ST_F(out, send_mono_ns) = in.send_mono_ns;
  return true;
}
bool FromWire(const ST_T(Consensus)& in, protocol::ConsensusPacket& out, std::string* why) {
  GetHeader(ST_F(in, header), out.header);
  if (!CheckKey(ST_F(in, vehicle), out.header.sender, "Consensus", why)) return false;
  if (ST_F(in, mass_size) > protocol::kMaxConsensusMass) {
    return Fail(why, "Consensus: mass_size " + std::to_string(ST_F(in, mass_size)) + " > 32");
  }
  if (ST_F(in, exchange) > 2) return Fail(why, "Consensus: exchange out of range");
  out.step = ST_F(in, step);
  out.exchange = static_cast<protocol::Exchange>(ST_F(in, exchange));
  out.round = ST_F(in, round);
  GetVec(ST_F(in, sender_position), out.sender_position);
  out.degree = ST_F(in, degree);
  out.mass_size = ST_F(in, mass_size);
  for (std::size_t i = 0; i < protocol::kMaxConsensusMass; ++i) {
    out.mass[i] = i < out.mass_size ? ST_F(in, mass)[i] : 0.0;
  }
  out.send_mono_ns = ST_F(in, send_mono_ns);
  return true;
}

// ---- TargetEstimate -------------------------------------------------------------------------------
bool ToWire(const protocol::TargetEstimatePacket& in, ST_T(TargetEstimate)& out,
            std::string* /*why*/) {
  ST_F(out, vehicle) = in.header.sender;
  ST_F(out, target) = in.target;
  PutHeader(in.header, ST_F(out, header));
  ST_F(out, step) = in.step;
  ST_F(out, valid) = in.valid;
  ST_F(out, stage) = static_cast<std::uint8_t>(in.stage);
  PutVec(ST_F(out, position), in.position);
  PutVec(ST_F(out, velocity), in.velocity);
  for (Eigen::Index r = 0; r < 4; ++r) {
    for (Eigen::Index c = 0; c < 4; ++c) {
      ST_F(out, covariance)[static_cast<std::size_t>(r * 4 + c)] = in.covariance(r, c);
    }
  }
  return true;
}
bool FromWire(const ST_T(TargetEstimate)& in, protocol::TargetEstimatePacket& out,
              std::string* why) {
  GetHeader(ST_F(in, header), out.header);
  if (!CheckKey(ST_F(in, vehicle), out.header.sender, "TargetEstimate", why)) return false;
  if (ST_F(in, stage) > 2) return Fail(why, "TargetEstimate: stage out of range");
  out.target = ST_F(in, target);
  out.step = ST_F(in, step);
  out.valid = ST_F(in, valid);
  out.stage = static_cast<protocol::FlightMode>(ST_F(in, stage));
  GetVec(ST_F(in, position), out.position);
  GetVec(ST_F(in, velocity), out.velocity);
  for (Eigen::Index r = 0; r < 4; ++r) {
    for (Eigen::Index c = 0; c < 4; ++c) {
      out.covariance(r, c) = ST_F(in, covariance)[static_cast<std::size_t>(r * 4 + c)];
    }
  }
  return true;
}

// ---- Setpoint -------------------------------------------------------------------------------------
bool ToWire(const SetpointPacket& in, ST_T(Setpoint)& out, std::string* /*why*/) {
  ST_F(out, vehicle) = in.vehicle;
  PutHeader(in.header, ST_F(out, header));
  ST_F(out, step) = in.step;
  PutVec(ST_F(out, position), in.position);
  PutVec(ST_F(out, velocity), in.velocity);
  ST_F(out, yaw_rad) = in.yaw_rad;
  ST_F(out, yaw_rate_rad_s) = in.yaw_rate_rad_s;
  PutVec(ST_F(out, look_at), in.look_at);
  return true;
}
bool FromWire(const ST_T(Setpoint)& in, SetpointPacket& out, std::string* /*why*/) {
  GetHeader(ST_F(in, header), out.header);
  out.vehicle = ST_F(in, vehicle);
  out.step = ST_F(in, step);
  GetVec(ST_F(in, position), out.position);
  GetVec(ST_F(in, velocity), out.velocity);
  out.yaw_rad = ST_F(in, yaw_rad);
  out.yaw_rate_rad_s = ST_F(in, yaw_rate_rad_s);
  GetVec(ST_F(in, look_at), out.look_at);
  return true;
}

// ---- Heartbeat ------------------------------------------------------------------------------------
bool ToWire(const HeartbeatPacket& in, ST_T(Heartbeat)& out, std::string* /*why*/) {
  ST_F(out, vehicle) = in.vehicle;
  ST_F(out, process) = static_cast<std::uint8_t>(in.process);
  PutHeader(in.header, ST_F(out, header));
  ST_F(out, state) = static_cast<std::uint8_t>(in.state);
  ST_F(out, uptime_ns) = in.uptime_ns;
  ST_F(out, last_step) = in.last_step;
  ST_F(out, messages_sent) = in.messages_sent;
  ST_F(out, messages_received) = in.messages_received;
  ST_F(out, messages_rejected) = in.messages_rejected;
  ST_F(out, messages_dropped) = in.messages_dropped;
  return true;
}
bool FromWire(const ST_T(Heartbeat)& in, HeartbeatPacket& out, std::string* why) {
  GetHeader(ST_F(in, header), out.header);
  if (ST_F(in, process) > kMaxProcessKind) return Fail(why, "Heartbeat: process out of range");
  if (ST_F(in, state) > kMaxProcessState) return Fail(why, "Heartbeat: state out of range");
  out.vehicle = ST_F(in, vehicle);
  out.process = static_cast<ProcessKind>(ST_F(in, process));
  out.state = static_cast<ProcessState>(ST_F(in, state));
  out.uptime_ns = ST_F(in, uptime_ns);
  out.last_step = ST_F(in, last_step);
  out.messages_sent = ST_F(in, messages_sent);
  out.messages_received = ST_F(in, messages_received);
  out.messages_rejected = ST_F(in, messages_rejected);
  out.messages_dropped = ST_F(in, messages_dropped);
  return true;
}

// ---- ClockTick ------------------------------------------------------------------------------------
bool ToWire(const ClockTickPacket& in, ST_T(ClockTick)& out, std::string* /*why*/) {
  PutHeader(in.header, ST_F(out, header));
  ST_F(out, step) = in.step;
  ST_F(out, sim_time_ns) = in.sim_time_ns;
  ST_F(out, step_period_ns) = in.step_period_ns;
  ST_F(out, realtime) = in.realtime;
  ST_F(out, stop) = in.stop;
  return true;
}
bool FromWire(const ST_T(ClockTick)& in, ClockTickPacket& out, std::string* /*why*/) {
  GetHeader(ST_F(in, header), out.header);
  out.step = ST_F(in, step);
  out.sim_time_ns = ST_F(in, sim_time_ns);
  out.step_period_ns = ST_F(in, step_period_ns);
  out.realtime = ST_F(in, realtime);
  out.stop = ST_F(in, stop);
  return true;
}

// ---- StepDone -------------------------------------------------------------------------------------
bool ToWire(const StepDonePacket& in, ST_T(StepDone)& out, std::string* /*why*/) {
  ST_F(out, vehicle) = in.vehicle;
  ST_F(out, process) = static_cast<std::uint8_t>(in.process);
  PutHeader(in.header, ST_F(out, header));
  ST_F(out, step) = in.step;
  ST_F(out, compute_ns) = in.compute_ns;
  return true;
}
bool FromWire(const ST_T(StepDone)& in, StepDonePacket& out, std::string* why) {
  GetHeader(ST_F(in, header), out.header);
  if (ST_F(in, process) > kMaxProcessKind) return Fail(why, "StepDone: process out of range");
  out.vehicle = ST_F(in, vehicle);
  out.process = static_cast<ProcessKind>(ST_F(in, process));
  out.step = ST_F(in, step);
  out.compute_ns = ST_F(in, compute_ns);
  return true;
}

// ---- GroundTruth ----------------------------------------------------------------------------------
bool ToWire(const GroundTruthPacket& in, ST_T(GroundTruth)& out, std::string* why) {
  if (in.target_count > kMaxTruthTargets) return Fail(why, "GroundTruth: target_count > 8");
  if (in.vehicle_count > kMaxTruthVehicles) return Fail(why, "GroundTruth: vehicle_count > 64");
  PutHeader(in.header, ST_F(out, header));
  ST_F(out, step) = in.step;
  ST_F(out, sim_time_s) = in.sim_time_s;
  ST_F(out, target_count) = in.target_count;
  for (std::size_t i = 0; i < kMaxTruthTargets; ++i) {
    auto& t = ST_F(out, targets)[i];
    if (i < in.target_count) {
      ST_F(t, id) = in.targets[i].id;
      PutVec(ST_F(t, position), in.targets[i].position);
      PutVec(ST_F(t, velocity), in.targets[i].velocity);
    } else {
      ST_F(t, id) = 0U;
      PutVec(ST_F(t, position), Vec2::Zero());
      PutVec(ST_F(t, velocity), Vec2::Zero());
    }
  }
  ST_F(out, vehicle_count) = in.vehicle_count;
  for (std::size_t i = 0; i < kMaxTruthVehicles; ++i) {
    auto& v = ST_F(out, vehicles)[i];
    if (i < in.vehicle_count) {
      ST_F(v, vehicle) = in.vehicles[i].vehicle;
      PutVec(ST_F(v, position), in.vehicles[i].position);
      PutVec(ST_F(v, velocity), in.vehicles[i].velocity);
      ST_F(v, yaw_rad) = in.vehicles[i].yaw_rad;
    } else {
      ST_F(v, vehicle) = 0U;
      PutVec(ST_F(v, position), Vec3::Zero());
      PutVec(ST_F(v, velocity), Vec3::Zero());
      ST_F(v, yaw_rad) = 0.0;
    }
  }
  return true;
}
bool FromWire(const ST_T(GroundTruth)& in, GroundTruthPacket& out, std::string* why) {
  GetHeader(ST_F(in, header), out.header);
  if (ST_F(in, target_count) > kMaxTruthTargets) return Fail(why, "GroundTruth: target_count > 8");
  if (ST_F(in, vehicle_count) > kMaxTruthVehicles) {
    return Fail(why, "GroundTruth: vehicle_count > 64");
  }
  out.step = ST_F(in, step);
  out.sim_time_s = ST_F(in, sim_time_s);
  out.target_count = ST_F(in, target_count);
  out.targets = {};
  for (std::size_t i = 0; i < out.target_count; ++i) {
    const auto& t = ST_F(in, targets)[i];
    out.targets[i].id = ST_F(t, id);
    GetVec(ST_F(t, position), out.targets[i].position);
    GetVec(ST_F(t, velocity), out.targets[i].velocity);
  }
  out.vehicle_count = ST_F(in, vehicle_count);
  out.vehicles = {};
  for (std::size_t i = 0; i < out.vehicle_count; ++i) {
    const auto& v = ST_F(in, vehicles)[i];
    out.vehicles[i].vehicle = ST_F(v, vehicle);
    GetVec(ST_F(v, position), out.vehicles[i].position);
    GetVec(ST_F(v, velocity), out.vehicles[i].velocity);
    out.vehicles[i].yaw_rad = ST_F(v, yaw_rad);
  }
  return true;
}

// ---- Videography ----------------------------------------------------------------------------------
// Unused entries go out as zeros (as GroundTruth's); counts are checked both ways.
bool ToWire(const protocol::ShotAssignmentPacket& in, ST_T(ShotAssignment)& out, std::string* why) {
  if (in.entry_count > protocol::kMaxAssignedShots) return Fail(why, "ShotAssignment: entry_count > 32");
  PutHeader(in.header, ST_F(out, header));
  ST_F(out, drones) = in.drones;
  ST_F(out, shots) = in.shots;
  ST_F(out, grid_dt_s) = in.grid_dt_s;
  ST_F(out, grid_size) = in.grid_size;
  ST_F(out, status) = in.status;
  ST_F(out, objective) = in.objective;
  ST_F(out, entry_count) = in.entry_count;
  for (std::size_t i = 0; i < protocol::kMaxAssignedShots; ++i) {
    auto& e = ST_F(out, entries)[i];
    const protocol::AssignedShotEntry blank{};
    const protocol::AssignedShotEntry& s = i < in.entry_count ? in.entries[i] : blank;
    if (s.reference_count > protocol::kMaxReferencePoints) {
      return Fail(why, "ShotAssignment: entries[" + std::to_string(i) + "].reference_count > 40");
    }
    const bool used = i < in.entry_count;
    ST_F(e, drone) = used ? s.drone : 0U;
    ST_F(e, shot) = s.shot;
    ST_F(e, start_s) = used ? s.start_s : 0.0;
    ST_F(e, end_s) = used ? s.end_s : 0.0;
    ST_F(e, shot_cost) = s.shot_cost;
    ST_F(e, transition_cost) = s.transition_cost;
    ST_F(e, reference_first) = s.reference_first;
    ST_F(e, reference_count) = s.reference_count;
    for (std::size_t k = 0; k < protocol::kMaxReferencePoints; ++k) {
      PutVec(ST_F(ST_F(e, reference)[k], position), k < s.reference_count ? s.reference[k] : Vec3(Vec3::Zero()));
    }
  }
  return true;
}
bool FromWire(const ST_T(ShotAssignment)& in, protocol::ShotAssignmentPacket& out, std::string* why) {
  GetHeader(ST_F(in, header), out.header);
  if (ST_F(in, entry_count) > protocol::kMaxAssignedShots) return Fail(why, "ShotAssignment: entry_count > 32");
  out.drones = ST_F(in, drones);
  out.shots = ST_F(in, shots);
  out.grid_dt_s = ST_F(in, grid_dt_s);
  out.grid_size = ST_F(in, grid_size);
  out.status = ST_F(in, status);
  out.objective = ST_F(in, objective);
  out.entry_count = ST_F(in, entry_count);
  out.entries = {};
  for (std::size_t i = 0; i < out.entry_count; ++i) {
    const auto& e = ST_F(in, entries)[i];
    protocol::AssignedShotEntry& s = out.entries[i];
    if (ST_F(e, reference_count) > protocol::kMaxReferencePoints) {
      return Fail(why, "ShotAssignment: entries[" + std::to_string(i) + "].reference_count > 40");
    }
    s.drone = ST_F(e, drone);
    s.shot = ST_F(e, shot);
    s.start_s = ST_F(e, start_s);
    s.end_s = ST_F(e, end_s);
    s.shot_cost = ST_F(e, shot_cost);
    s.transition_cost = ST_F(e, transition_cost);
    s.reference_first = ST_F(e, reference_first);
    s.reference_count = ST_F(e, reference_count);
    s.reference.fill(Vec3::Zero());
    for (std::size_t k = 0; k < s.reference_count; ++k) GetVec(ST_F(ST_F(e, reference)[k], position), s.reference[k]);
  }
  return true;
}

bool ToWire(const protocol::PredictedTrajectoryPacket& in, ST_T(PredictedTrajectory)& out, std::string* why) {
  if (in.point_count > protocol::kMaxPredictionPoints) return Fail(why, "PredictedTrajectory: point_count > 64");
  ST_F(out, drone) = in.header.sender;
  PutHeader(in.header, ST_F(out, header));
  ST_F(out, step) = in.step;
  ST_F(out, dt_s) = in.dt_s;
  for (std::size_t i = 0; i < 6; ++i) {
    ST_F(out, state)[i] = in.state[i];
    ST_F(out, input)[i] = in.input[i];
  }
  ST_F(out, mpc_status) = in.mpc_status;
  ST_F(out, mpc_iterations) = in.mpc_iterations;
  ST_F(out, solve_ms) = in.solve_ms;
  ST_F(out, solve_cpu_ms) = in.solve_cpu_ms;
  ST_F(out, point_count) = in.point_count;
  for (std::size_t k = 0; k < protocol::kMaxPredictionPoints; ++k) {
    PutVec(ST_F(ST_F(out, points)[k], position), k < in.point_count ? in.points[k] : Vec3(Vec3::Zero()));
  }
  return true;
}
bool FromWire(const ST_T(PredictedTrajectory)& in, protocol::PredictedTrajectoryPacket& out, std::string* why) {
  GetHeader(ST_F(in, header), out.header);
  if (!CheckKey(ST_F(in, drone), out.header.sender, "PredictedTrajectory", why)) return false;
  if (ST_F(in, point_count) > protocol::kMaxPredictionPoints) return Fail(why, "PredictedTrajectory: point_count > 64");
  out.step = ST_F(in, step);
  out.dt_s = ST_F(in, dt_s);
  for (std::size_t i = 0; i < 6; ++i) {
    out.state[i] = ST_F(in, state)[i];
    out.input[i] = ST_F(in, input)[i];
  }
  out.mpc_status = ST_F(in, mpc_status);
  out.mpc_iterations = ST_F(in, mpc_iterations);
  out.solve_ms = ST_F(in, solve_ms);
  out.solve_cpu_ms = ST_F(in, solve_cpu_ms);
  out.point_count = ST_F(in, point_count);
  out.points.fill(Vec3::Zero());  // Eigen's default constructor leaves its coefficients unset
  for (std::size_t k = 0; k < out.point_count; ++k) GetVec(ST_F(ST_F(in, points)[k], position), out.points[k]);
  return true;
}

bool ToWire(const protocol::FilmedTargetPacket& in, ST_T(FilmedTarget)& out, std::string* /*why*/) {
  PutHeader(in.header, ST_F(out, header));
  ST_F(out, step) = in.step;
  ST_F(out, sim_time_s) = in.sim_time_s;
  PutVec(ST_F(out, position), in.position);
  ST_F(out, heading_rad) = in.heading_rad;
  ST_F(out, speed_mps) = in.speed_mps;
  ST_F(out, yaw_rate_rad_s) = in.yaw_rate_rad_s;
  ST_F(out, stop) = in.stop;
  return true;
}
bool FromWire(const ST_T(FilmedTarget)& in, protocol::FilmedTargetPacket& out, std::string* /*why*/) {
  GetHeader(ST_F(in, header), out.header);
  out.step = ST_F(in, step);
  out.sim_time_s = ST_F(in, sim_time_s);
  GetVec(ST_F(in, position), out.position);
  out.heading_rad = ST_F(in, heading_rad);
  out.speed_mps = ST_F(in, speed_mps);
  out.yaw_rate_rad_s = ST_F(in, yaw_rate_rad_s);
  out.stop = ST_F(in, stop);
  return true;
}

bool ToWire(const protocol::TargetPredictionPacket& in, ST_T(TargetPrediction)& out, std::string* why) {
  if (in.point_count > protocol::kMaxPredictionPoints) return Fail(why, "TargetPrediction: point_count > 64");
  ST_F(out, drone) = in.header.sender;
  PutHeader(in.header, ST_F(out, header));
  ST_F(out, step) = in.step;
  ST_F(out, sim_time_s) = in.sim_time_s;
  PutVec(ST_F(out, position), in.position);
  ST_F(out, heading_rad) = in.heading_rad;
  ST_F(out, speed_mps) = in.speed_mps;
  ST_F(out, yaw_rate_rad_s) = in.yaw_rate_rad_s;
  ST_F(out, stop) = in.stop;
  ST_F(out, point_count) = in.point_count;
  for (std::size_t k = 0; k < protocol::kMaxPredictionPoints; ++k) {
    const bool used = k < in.point_count;
    PutVec(ST_F(ST_F(out, points)[k], position), used ? in.points[k] : Vec3(Vec3::Zero()));
    ST_F(out, headings)[k] = used ? in.headings[k] : 0.0;
  }
  return true;
}
bool FromWire(const ST_T(TargetPrediction)& in, protocol::TargetPredictionPacket& out, std::string* why) {
  GetHeader(ST_F(in, header), out.header);
  if (!CheckKey(ST_F(in, drone), out.header.sender, "TargetPrediction", why)) return false;
  if (ST_F(in, point_count) > protocol::kMaxPredictionPoints) return Fail(why, "TargetPrediction: point_count > 64");
  out.step = ST_F(in, step);
  out.sim_time_s = ST_F(in, sim_time_s);
  GetVec(ST_F(in, position), out.position);
  out.heading_rad = ST_F(in, heading_rad);
  out.speed_mps = ST_F(in, speed_mps);
  out.yaw_rate_rad_s = ST_F(in, yaw_rate_rad_s);
  out.stop = ST_F(in, stop);
  out.point_count = ST_F(in, point_count);
  out.points.fill(Vec3::Zero());  // Eigen's default constructor leaves its coefficients unset
  out.headings.fill(0.0);
  for (std::size_t k = 0; k < out.point_count; ++k) {
    GetVec(ST_F(ST_F(in, points)[k], position), out.points[k]);
    out.headings[k] = ST_F(in, headings)[k];
  }
  return true;
}
