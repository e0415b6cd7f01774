#pragma once
/// Vendor-neutral videography messages (IDL idl/swarmtrack/msg/Videography.idl, field for field;
/// units, frames and invalid values are stated there and per field here). World frame W: x east,
/// y north, z up.

#include <array>
#include <cstdint>
#include <string>

#include "swarmtrack/core/types.h"
#include "swarmtrack/protocol/packets.h"

namespace swarmtrack::protocol {

/// header.sender of the shot planner process.
inline constexpr VehicleId kPlannerSender = 0xFFFF0001U;

inline constexpr std::size_t kMaxAssignedShots = 32;     ///< ShotAssignment.entries
inline constexpr std::size_t kMaxReferencePoints = 40;   ///< AssignedShotEntry.reference
inline constexpr std::size_t kMaxPredictionPoints = 64;  ///< PredictedTrajectory.points
inline constexpr std::uint32_t kMaxVideographyDrones = 16;
inline constexpr std::uint32_t kMaxVideographyShots = 64;

/// One assigned shot and the window of its reference x̃ the drone flies (IDL AssignedShotEntry).
struct AssignedShotEntry {
  std::uint32_t drone = 0xFFFFFFFFU;                  ///< 0-based, < ShotAssignmentPacket::drones
  std::uint32_t shot = 0;                             ///< 0-based shot of the scenario, < shots
  double start_s = kNaN, end_s = kNaN;                ///< s since the lap start, 0 <= start < end
  double shot_cost = 0.0, transition_cost = 0.0;      ///< H_shot, H_trans, finite
  std::uint32_t reference_first = 0;                  ///< lap-grid index of reference[0]
  std::uint8_t reference_count = 0;                   ///< used entries, 1..kMaxReferencePoints
  std::array<Vec3, kMaxReferencePoints> reference{};  ///< x̃, W, m
};

/// The planner's assignment (IDL ShotAssignment); header.sender = kPlannerSender.
struct ShotAssignmentPacket {
  Header header;
  std::uint32_t drones = 0;      ///< team size, 1..kMaxVideographyDrones
  std::uint32_t shots = 0;       ///< shots of the scenario, 1..kMaxVideographyShots
  double grid_dt_s = kNaN;       ///< the lap grid's period, s, > 0
  std::uint32_t grid_size = 0;   ///< points on the lap grid, >= 2
  std::uint8_t status = 0;       ///< 0 optimal, 1 time limit with a solution
  double objective = kNaN;       ///< (3a), finite
  std::uint8_t entry_count = 0;  ///< 1..kMaxAssignedShots
  std::array<AssignedShotEntry, kMaxAssignedShots> entries{};
};

/// One drone's state, input and predicted trajectory of control step `step` (IDL
/// PredictedTrajectory); key drone == header.sender.
struct PredictedTrajectoryPacket {
  Header header;
  std::uint64_t step = 0;
  double dt_s = kNaN;             ///< control period, s, > 0
  std::array<double, 6> state{};  ///< x_k: p (W, m), v_xy (W, m/s), yaw (W, rad)
  std::array<double, 6> input{};  ///< u_k: roll, pitch (rad), yaw rate (rad/s), vz (m/s), tilt, pan (rad)
  std::uint8_t mpc_status = 255;  ///< 0 converged, 1 budget cut, 2 failed, 3 invalid input, 255 no solve
  std::uint32_t mpc_iterations = 0;
  double solve_ms = 0.0, solve_cpu_ms = 0.0;        ///< ms, >= 0
  std::uint8_t point_count = 0;                     ///< 0..kMaxPredictionPoints
  std::array<Vec3, kMaxPredictionPoints> points{};  ///< x_{k+1}.., W, m
};
inline constexpr std::uint8_t kNoSolve = 255;

/// The filmed target of one step as the drones sense it (IDL FilmedTarget); sender = world.
struct FilmedTargetPacket {
  Header header;
  std::uint64_t step = 0;
  double sim_time_s = 0.0;               ///< t_k, s, >= 0
  Vec3 position = Vec3::Constant(kNaN);  ///< W, m
  double heading_rad = kNaN;             ///< W, rad
  double speed_mps = kNaN;               ///< m/s, >= 0
  double yaw_rate_rad_s = kNaN;          ///< rad/s
  bool stop = false;                     ///< the run is over
};

/// One drone's sensing of the target at one step (IDL TargetPrediction); key drone == header.sender
/// (0-based drone): the measured target at t_k and its prediction over the MPC's horizon.
struct TargetPredictionPacket {
  Header header;
  std::uint64_t step = 0;
  double sim_time_s = 0.0;                              ///< t_k, s, >= 0
  Vec3 position = Vec3::Constant(kNaN);                 ///< measured at t_k, W, m
  double heading_rad = kNaN;                            ///< measured, W, rad
  double speed_mps = kNaN;                              ///< measured, m/s, >= 0
  double yaw_rate_rad_s = kNaN;                         ///< measured, rad/s
  bool stop = false;                                    ///< the run is over (point_count 0)
  std::uint8_t point_count = 0;                         ///< the horizon N, 1..kMaxPredictionPoints; 0 with stop
  std::array<Vec3, kMaxPredictionPoints> points{};      ///< target at t_{k+1}.., W, m
  std::array<double, kMaxPredictionPoints> headings{};  ///< ψ_t at t_{k+1}.., W, rad
};

/// Checks a packet from outside the process: false and the field named on NaN, out-of-range values
/// or inconsistent counts (bounds: coordinates |x| <= 1e6 m, times in [0, 1e6] s).
bool IsValid(const ShotAssignmentPacket& p, std::string* why);
bool IsValid(const PredictedTrajectoryPacket& p, std::string* why);
bool IsValid(const FilmedTargetPacket& p, std::string* why);
bool IsValid(const TargetPredictionPacket& p, std::string* why);

}  // namespace swarmtrack::protocol
