#pragma once
// Test samples of every message type with every field set to a distinct value, and a dump of every
// field (hex floats) for exact comparison. Shared by the unit and integration tests.

#include <cstdio>
#include <sstream>
#include <string>

#include "swarmtrack/transport/transport.h"

namespace swarmtrack::transport::testing {

inline std::string F(double d) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", d);
  return buf;
}
template <typename V>
std::string FV(const V& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += F(v(i)) + ",";
  return s + "]";
}
inline std::string H(const Header& h) {
  return "h{" + std::to_string(h.sender) + "," + std::to_string(h.sequence) + "," +
         std::to_string(h.stamp_ns) + "}";
}

inline std::string Dump(const VehicleStatePacket& m) {
  std::ostringstream s;
  s << H(m.header) << m.step << FV(m.position) << FV(m.velocity) << F(m.yaw_rad)
    << int{static_cast<std::uint8_t>(m.mode)} << m.has_centre << FV(m.orbit_centre);
  return s.str();
}
inline std::string Dump(const ObservationPacket& m) {
  std::ostringstream s;
  s << H(m.header) << m.step << m.target_visible << F(m.bearing_rad) << F(m.yaw_rad)
    << FV(m.gps_position) << F(m.gimbal_yaw_rad) << F(m.gimbal_roll_rad) << F(m.gimbal_pitch_rad);
  return s.str();
}
inline std::string Dump(const ConsensusPacket& m) {
  std::ostringstream s;
  s << H(m.header) << m.step << int{static_cast<std::uint8_t>(m.exchange)} << "," << int{m.round}
    << FV(m.sender_position) << m.degree << "," << int{m.mass_size} << "[";
  for (double d : m.mass) s << F(d) << ",";
  s << "]" << m.send_mono_ns;
  return s.str();
}
inline std::string Dump(const TargetEstimatePacket& m) {
  std::ostringstream s;
  s << H(m.header) << m.target << "," << m.step << m.valid << int{static_cast<std::uint8_t>(m.stage)} << FV(m.position)
    << FV(m.velocity) << FV(m.covariance.reshaped());
  return s.str();
}
inline std::string Dump(const SetpointPacket& m) {
  std::ostringstream s;
  s << H(m.header) << m.vehicle << "," << m.step << FV(m.position) << FV(m.velocity) << F(m.yaw_rad)
    << F(m.yaw_rate_rad_s) << FV(m.look_at);
  return s.str();
}
inline std::string Dump(const HeartbeatPacket& m) {
  std::ostringstream s;
  s << H(m.header) << m.vehicle << "," << int{static_cast<std::uint8_t>(m.process)} << ","
    << int{static_cast<std::uint8_t>(m.state)} << "," << m.uptime_ns << "," << m.last_step << ","
    << m.messages_sent << "," << m.messages_received << "," << m.messages_rejected << ","
    << m.messages_dropped;
  return s.str();
}
inline std::string Dump(const ClockTickPacket& m) {
  std::ostringstream s;
  s << H(m.header) << m.step << "," << m.sim_time_ns << "," << m.step_period_ns << "," << m.realtime
    << m.stop;
  return s.str();
}
inline std::string Dump(const StepDonePacket& m) {
  std::ostringstream s;
  s << H(m.header) << m.vehicle << "," << int{static_cast<std::uint8_t>(m.process)} << "," << m.step
    << "," << m.compute_ns;
  return s.str();
}
inline std::string Dump(const GroundTruthPacket& m) {
  std::ostringstream s;
  s << H(m.header) << m.step << F(m.sim_time_s) << int{m.target_count} << "[";
  for (const auto& t : m.targets) s << t.id << FV(t.position) << FV(t.velocity) << ";";
  s << "]" << int{m.vehicle_count} << "[";
  for (const auto& v : m.vehicles) s << v.vehicle << FV(v.position) << FV(v.velocity) << F(v.yaw_rad) << ";";
  s << "]";
  return s.str();
}

/// Values distinct per field (and per `seed`), including NaN, negative zero-free doubles.
inline Header MakeHeader(VehicleId sender, std::uint64_t seed) {
  return Header{sender, 1000 + seed, -123456789 + static_cast<std::int64_t>(seed)};
}

inline VehicleStatePacket MakeVehicleState(VehicleId v = 3, std::uint64_t seed = 1) {
  VehicleStatePacket m;
  m.header = MakeHeader(v, seed);
  m.step = 77 + seed;
  m.position = Vec3(1.25, -2.5, 30.0 + static_cast<double>(seed));
  m.velocity = Vec3(0.1, 0.2, -0.3);
  m.yaw_rad = 1.0471975511965976;
  m.mode = protocol::FlightMode::kTrack;
  m.has_centre = true;
  m.orbit_centre = Vec2(-100.5, 200.25);
  return m;
}
inline ObservationPacket MakeObservation(VehicleId v = 4, std::uint64_t seed = 2) {
  ObservationPacket m;
  m.header = MakeHeader(v, seed);
  m.step = 12345678901ULL + seed;
  m.target_visible = true;
  m.bearing_rad = -0.3333333333333333;
  m.yaw_rad = 3.141592653589793;
  m.gps_position = Vec3(1e6, -1e-6, kNaN);
  m.gimbal_yaw_rad = -2.718281828459045;
  m.gimbal_roll_rad = 0.1 + 1e-9 * static_cast<double>(seed);
  m.gimbal_pitch_rad = 1.5707963267948966;
  return m;
}
/// A value with a distinctive 8-byte pattern, written into messages whose bytes are looked for on
/// the wire (the DDS Security capture test): found in plaintext, never in an encrypted capture.
inline constexpr double kWireMarker = 4321.123456789012;

inline ConsensusPacket MakeConsensus(VehicleId v = 5, std::uint64_t seed = 3) {
  ConsensusPacket m;
  m.header = MakeHeader(v, seed);
  m.step = 9 + seed;
  m.exchange = protocol::Exchange::kEstimateWls;
  m.round = 17;
  m.sender_position = Vec3(10.0, 20.0, 30.0);
  m.degree = 4;
  m.mass_size = 29;
  m.send_mono_ns = 123'456'789'012 + static_cast<std::int64_t>(seed);
  for (std::size_t i = 0; i < m.mass.size(); ++i) {
    m.mass[i] = i < m.mass_size ? 0.5 * static_cast<double>(i) - 3.0 + 1e-9 * static_cast<double>(seed)
                                : 0.0;
  }
  return m;
}
inline TargetEstimatePacket MakeTargetEstimate(VehicleId v = 6, std::uint64_t seed = 4) {
  TargetEstimatePacket m;
  m.header = MakeHeader(v, seed);
  m.target = static_cast<std::uint32_t>(37 + seed % 20);
  m.step = 500 + seed;
  m.valid = true;
  m.stage = protocol::FlightMode::kApproach;
  m.position = Vec2(123.456, -654.321);
  m.velocity = Vec2(1.5, -0.75);
  for (Eigen::Index r = 0; r < 4; ++r) {
    for (Eigen::Index c = 0; c < 4; ++c) m.covariance(r, c) = static_cast<double>(r * 10 + c) + 0.125;
  }
  return m;
}
inline SetpointPacket MakeSetpoint(VehicleId v = 7, std::uint64_t seed = 5) {
  SetpointPacket m;
  m.header = MakeHeader(v, seed);
  m.vehicle = v + 100;
  m.step = 42 + seed;
  m.position = Vec3(5.0, 6.0, 7.0);
  m.velocity = Vec3(kNaN, 0.5, -0.5);
  m.yaw_rad = -1.5;
  m.yaw_rate_rad_s = 0.25;
  m.look_at = Vec2(-12.5, 1e-300);
  return m;
}
inline HeartbeatPacket MakeHeartbeat(VehicleId v = 8, std::uint64_t seed = 6) {
  HeartbeatPacket m;
  m.header = MakeHeader(v, seed);
  m.vehicle = v;
  m.process = ProcessKind::kEstimator;
  m.state = ProcessState::kDegraded;
  m.uptime_ns = 987654321012ULL + seed;
  m.last_step = 99;
  m.messages_sent = 1;
  m.messages_received = 2;
  m.messages_rejected = 3;
  m.messages_dropped = 4;
  return m;
}
inline ClockTickPacket MakeClockTick(std::uint64_t seed = 7) {
  ClockTickPacket m;
  m.header = MakeHeader(protocol::kWorldSender, seed);
  m.step = 31 + seed;
  m.sim_time_ns = 3'100'000'000LL;
  m.step_period_ns = 100'000'000LL;
  m.realtime = false;
  m.stop = true;
  return m;
}
inline StepDonePacket MakeStepDone(VehicleId v = 9, std::uint64_t seed = 8) {
  StepDonePacket m;
  m.header = MakeHeader(v, seed);
  m.vehicle = v;
  m.process = ProcessKind::kControl;
  m.step = 31 + seed;
  m.compute_ns = 123456;
  return m;
}
inline GroundTruthPacket MakeGroundTruth(std::uint64_t seed = 9) {
  GroundTruthPacket m;
  m.header = MakeHeader(protocol::kWorldSender, seed);
  m.step = 64 + seed;
  m.sim_time_s = 6.4;
  m.target_count = 2;
  m.targets[0] = TargetTruth{0, Vec2(1.0, 2.0), Vec2(0.1, 0.2)};
  m.targets[1] = TargetTruth{1, Vec2(-1.0, -2.0), Vec2(-0.1, -0.2)};
  m.vehicle_count = 5;
  for (std::size_t i = 0; i < m.vehicle_count; ++i) {
    const double d = static_cast<double>(i);
    m.vehicles[i] = VehicleTruth{static_cast<VehicleId>(i), Vec3(d, 2 * d, 50.0), Vec3(-d, d, 0.0), 0.1 * d};
  }
  return m;
}

// ---- Videography ----------------------------------------------------------------------------------
inline std::string Dump(const ShotAssignmentPacket& m) {
  std::ostringstream s;
  s << H(m.header) << m.drones << "," << m.shots << F(m.grid_dt_s) << m.grid_size << int{m.status} << F(m.objective)
    << int{m.entry_count};
  for (std::size_t i = 0; i < m.entry_count; ++i) {
    const auto& e = m.entries[i];
    s << "{" << e.drone << "," << e.shot << F(e.start_s) << F(e.end_s) << F(e.shot_cost) << F(e.transition_cost)
      << e.reference_first << "," << int{e.reference_count};
    for (std::size_t k = 0; k < e.reference_count; ++k) s << FV(e.reference[k]);
    s << "}";
  }
  return s.str();
}
inline std::string Dump(const PredictedTrajectoryPacket& m) {
  std::ostringstream s;
  s << H(m.header) << m.step << F(m.dt_s);
  for (double v : m.state) s << F(v);
  for (double v : m.input) s << F(v);
  s << int{m.mpc_status} << "," << m.mpc_iterations << F(m.solve_ms) << F(m.solve_cpu_ms) << int{m.point_count};
  for (std::size_t k = 0; k < m.point_count; ++k) s << FV(m.points[k]);
  return s.str();
}
inline std::string Dump(const FilmedTargetPacket& m) {
  std::ostringstream s;
  s << H(m.header) << m.step << F(m.sim_time_s) << FV(m.position) << F(m.heading_rad) << F(m.speed_mps)
    << F(m.yaw_rate_rad_s) << m.stop;
  return s.str();
}
inline std::string Dump(const TargetPredictionPacket& m) {
  std::ostringstream s;
  s << H(m.header) << m.step << F(m.sim_time_s) << FV(m.position) << F(m.heading_rad) << F(m.speed_mps)
    << F(m.yaw_rate_rad_s) << m.stop << "," << int{m.point_count};
  for (std::size_t k = 0; k < m.point_count; ++k) s << FV(m.points[k]) << F(m.headings[k]);
  return s.str();
}
inline ShotAssignmentPacket MakeShotAssignment(std::uint64_t seed = 10) {
  ShotAssignmentPacket m;
  m.header = MakeHeader(protocol::kPlannerSender, seed);
  m.drones = 2;
  m.shots = 9;
  m.grid_dt_s = 0.5;
  m.grid_size = 181;
  m.status = 0;
  m.objective = 10.33;
  m.entry_count = static_cast<std::uint8_t>(protocol::kMaxAssignedShots);
  for (std::size_t i = 0; i < m.entry_count; ++i) {
    auto& e = m.entries[i];
    const double d = static_cast<double>(i);
    e.drone = static_cast<std::uint32_t>(i % 2);
    e.shot = static_cast<std::uint32_t>(i % 9);
    e.start_s = 1.5 * d;
    e.end_s = 1.5 * d + 1.25;
    e.shot_cost = 0.1 * d + 1.0 / 3.0;
    e.transition_cost = -0.0 + 0.01 * d;
    e.reference_first = static_cast<std::uint32_t>(3 * i);
    e.reference_count = static_cast<std::uint8_t>(1 + i % protocol::kMaxReferencePoints);
    for (std::size_t k = 0; k < e.reference_count; ++k) e.reference[k] = Vec3(d, -static_cast<double>(k), 1.0 / (d + 3.0));
  }
  m.entries[0].reference_count = static_cast<std::uint8_t>(protocol::kMaxReferencePoints);
  for (std::size_t k = 0; k < protocol::kMaxReferencePoints; ++k) m.entries[0].reference[k] = Vec3(0.5, 1e-17, -3.0 * static_cast<double>(k));
  return m;
}
inline PredictedTrajectoryPacket MakePredictedTrajectory(std::uint64_t seed = 11) {
  PredictedTrajectoryPacket m;
  m.header = MakeHeader(1, seed);
  m.step = 77 + seed;
  m.dt_s = 0.1;
  m.state = {1.0, -2.0, 2.5, 0.25, -0.125, 3.0};
  m.input = {0.01, -0.02, 0.3, -0.4, 0.5, -0.6};
  m.mpc_status = 1;
  m.mpc_iterations = 15;
  m.solve_ms = 8.7;
  m.solve_cpu_ms = 5.1;
  m.point_count = static_cast<std::uint8_t>(protocol::kMaxPredictionPoints);
  for (std::size_t k = 0; k < m.point_count; ++k) {
    const double d = static_cast<double>(k);
    m.points[k] = Vec3(d / 7.0, -d, 2.0 + d / 64.0);
  }
  return m;
}
inline FilmedTargetPacket MakeFilmedTarget(std::uint64_t seed = 12) {
  FilmedTargetPacket m;
  m.header = MakeHeader(protocol::kWorldSender, seed);
  m.step = 33 + seed;
  m.sim_time_s = 4.5;
  m.position = Vec3(-4.0, 1.0 / 3.0, 0.15);
  m.heading_rad = -2.5;
  m.speed_mps = 0.7;
  m.yaw_rate_rad_s = 0.05;
  m.stop = true;
  return m;
}

inline TargetPredictionPacket MakeTargetPrediction(std::uint64_t seed = 13) {
  TargetPredictionPacket m;
  m.header = MakeHeader(1, seed);
  m.step = 41 + seed;
  m.sim_time_s = 5.5;
  m.position = Vec3(2.0, -1.0 / 3.0, 0.15);
  m.heading_rad = 1.25;
  m.speed_mps = 0.9;
  m.yaw_rate_rad_s = -0.07;
  m.point_count = static_cast<std::uint8_t>(protocol::kMaxPredictionPoints);
  for (std::size_t k = 0; k < m.point_count; ++k) {
    const double d = static_cast<double>(k);
    m.points[k] = Vec3(2.0 + d / 9.0, -d / 3.0, 0.15);
    m.headings[k] = 1.25 - 0.007 * d;
  }
  return m;
}

}  // namespace swarmtrack::transport::testing
