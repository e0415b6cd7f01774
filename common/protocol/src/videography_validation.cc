#include <cmath>
#include <sstream>

#include "swarmtrack/protocol/bounds.h"
#include "swarmtrack/protocol/videography_packets.h"

namespace swarmtrack::protocol {
namespace {

using bounds::kMaxAbsCoordinateM;
using bounds::kMaxSpeedMps;
using bounds::kMaxTimeS;

bool Fail(std::string* why, const std::string& message) {
  if (why != nullptr) *why = message;
  return false;
}

bool CheckHeader(const Header& h, std::string* why) {
  if (h.sender == kInvalidVehicle) return Fail(why, "header.sender is the invalid id");
  if (h.sequence == 0) return Fail(why, "header.sequence is 0 (sequences start at 1)");
  if (h.stamp_ns < 0) return Fail(why, "header.stamp_ns is negative");
  return true;
}

bool CheckPoint(const Vec3& p, const std::string& field, std::string* why) {
  if (!p.allFinite()) return Fail(why, field + " is not finite");
  if (p.cwiseAbs().maxCoeff() > kMaxAbsCoordinateM) return Fail(why, field + " is out of range (|x| > 1e6 m)");
  return true;
}

bool CheckFinite(double v, double lo, double hi, const std::string& field, std::string* why) {
  if (!std::isfinite(v) || v < lo || v > hi) {
    std::ostringstream s;
    s << field << " is not in [" << lo << ", " << hi << "] (got " << v << ")";
    return Fail(why, s.str());
  }
  return true;
}

}  // namespace

bool IsValid(const ShotAssignmentPacket& p, std::string* why) {
  if (!CheckHeader(p.header, why)) return false;
  if (p.header.sender != kPlannerSender) return Fail(why, "header.sender is not the planner");
  if (p.drones == 0 || p.drones > kMaxVideographyDrones) return Fail(why, "drones is outside [1, 16]");
  if (p.shots == 0 || p.shots > kMaxVideographyShots) return Fail(why, "shots is outside [1, 64]");
  if (!CheckFinite(p.grid_dt_s, 1e-6, 1e3, "grid_dt_s", why)) return false;
  if (p.grid_size < 2) return Fail(why, "grid_size is below 2");
  if (p.status > 1) return Fail(why, "status is neither optimal (0) nor time limit (1)");
  if (!std::isfinite(p.objective)) return Fail(why, "objective is not finite");
  if (p.entry_count == 0 || p.entry_count > kMaxAssignedShots) return Fail(why, "entry_count is outside [1, 32]");
  for (std::size_t i = 0; i < p.entry_count; ++i) {
    const AssignedShotEntry& e = p.entries[i];
    const std::string f = "entries[" + std::to_string(i) + "]";
    if (e.drone >= p.drones) return Fail(why, f + ".drone " + std::to_string(e.drone) + " >= drones");
    if (e.shot >= p.shots) return Fail(why, f + ".shot " + std::to_string(e.shot) + " >= shots");
    if (!CheckFinite(e.start_s, 0.0, kMaxTimeS, f + ".start_s", why)) return false;
    if (!CheckFinite(e.end_s, 0.0, kMaxTimeS, f + ".end_s", why)) return false;
    if (e.end_s <= e.start_s) return Fail(why, f + ".end_s is not after start_s");
    if (!std::isfinite(e.shot_cost) || !std::isfinite(e.transition_cost))
      return Fail(why, f + ": a cost is not finite");
    if (e.reference_count == 0 || e.reference_count > kMaxReferencePoints)
      return Fail(why, f + ".reference_count is outside [1, 40]");
    if (std::uint64_t{e.reference_first} + e.reference_count > p.grid_size)
      return Fail(why, f + ".reference runs past the grid");
    for (std::size_t k = 0; k < e.reference_count; ++k) {
      if (!CheckPoint(e.reference[k], f + ".reference[" + std::to_string(k) + "]", why)) return false;
    }
  }
  return true;
}

bool IsValid(const PredictedTrajectoryPacket& p, std::string* why) {
  if (!CheckHeader(p.header, why)) return false;
  if (p.header.sender >= kMaxVideographyDrones) return Fail(why, "header.sender is not a drone (>= 16)");
  if (!CheckFinite(p.dt_s, 1e-6, 1e3, "dt_s", why)) return false;
  if (!CheckPoint(Vec3(p.state[0], p.state[1], p.state[2]), "state[0..2]", why)) return false;
  if (!CheckFinite(p.state[3], -kMaxSpeedMps, kMaxSpeedMps, "state[3]", why)) return false;
  if (!CheckFinite(p.state[4], -kMaxSpeedMps, kMaxSpeedMps, "state[4]", why)) return false;
  if (!CheckFinite(p.state[5], -1e6, 1e6, "state[5]", why)) return false;
  for (std::size_t i = 0; i < p.input.size(); ++i) {
    if (!CheckFinite(p.input[i], -1e3, 1e3, "input[" + std::to_string(i) + "]", why)) return false;
  }
  if (p.mpc_status > 3 && p.mpc_status != kNoSolve) return Fail(why, "mpc_status is not a known status");
  if (!CheckFinite(p.solve_ms, 0.0, 1e9, "solve_ms", why)) return false;
  if (!CheckFinite(p.solve_cpu_ms, 0.0, 1e9, "solve_cpu_ms", why)) return false;
  if (p.point_count > kMaxPredictionPoints) return Fail(why, "point_count is above 64");
  for (std::size_t k = 0; k < p.point_count; ++k) {
    if (!CheckPoint(p.points[k], "points[" + std::to_string(k) + "]", why)) return false;
  }
  return true;
}

bool IsValid(const FilmedTargetPacket& p, std::string* why) {
  if (!CheckHeader(p.header, why)) return false;
  if (p.header.sender != kWorldSender) return Fail(why, "header.sender is not the world");
  if (!CheckFinite(p.sim_time_s, 0.0, kMaxTimeS, "sim_time_s", why)) return false;
  if (p.stop) return true;
  if (!CheckPoint(p.position, "position", why)) return false;
  if (!CheckFinite(p.heading_rad, -1e3, 1e3, "heading_rad", why)) return false;
  if (!CheckFinite(p.speed_mps, 0.0, kMaxSpeedMps, "speed_mps", why)) return false;
  if (!CheckFinite(p.yaw_rate_rad_s, -1e3, 1e3, "yaw_rate_rad_s", why)) return false;
  return true;
}

bool IsValid(const TargetPredictionPacket& p, std::string* why) {
  if (!CheckHeader(p.header, why)) return false;
  if (p.header.sender >= kMaxVideographyDrones) return Fail(why, "header.sender is not a drone (>= 16)");
  if (!CheckFinite(p.sim_time_s, 0.0, kMaxTimeS, "sim_time_s", why)) return false;
  if (p.stop) {
    if (p.point_count != 0) return Fail(why, "point_count is not 0 with stop");
    return true;
  }
  if (!CheckPoint(p.position, "position", why)) return false;
  if (!CheckFinite(p.heading_rad, -1e3, 1e3, "heading_rad", why)) return false;
  if (!CheckFinite(p.speed_mps, 0.0, kMaxSpeedMps, "speed_mps", why)) return false;
  if (!CheckFinite(p.yaw_rate_rad_s, -1e3, 1e3, "yaw_rate_rad_s", why)) return false;
  if (p.point_count == 0 || p.point_count > kMaxPredictionPoints)
    return Fail(why, "point_count is outside [1, 64] (without stop)");
  for (std::size_t k = 0; k < p.point_count; ++k) {
    if (!CheckPoint(p.points[k], "points[" + std::to_string(k) + "]", why)) return false;
    // The measured heading plus at most 64 steps of yaw rate.
    if (!CheckFinite(p.headings[k], -1e6, 1e6, "headings[" + std::to_string(k) + "]", why)) return false;
  }
  return true;
}

}  // namespace swarmtrack::protocol
