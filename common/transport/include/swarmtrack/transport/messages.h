#pragma once
/// Vendor-neutral messages that protocol/packets.h does not have (yet): setpoints, heartbeats, the
/// lockstep clock and the simulated ground truth. Each mirrors its IDL type in
/// idl/swarmtrack/msg/ field for field; units, frames and invalid values are stated per field.
/// World frame W: x east, y north, z up.

#include <array>
#include <cstdint>

#include "swarmtrack/core/types.h"
#include "swarmtrack/protocol/packets.h"

namespace swarmtrack::transport {

using protocol::Header;

/// Which kind of process sent a heartbeat / step acknowledgment (wire value = enum value).
enum class ProcessKind : std::uint8_t {
  kWorld = 0,
  kSensing = 1,
  kEstimator = 2,
  kControl = 3,
  kLauncher = 4,
  kTool = 5,
};
inline constexpr std::uint8_t kMaxProcessKind = 5;

/// Health a process reports (wire value = enum value).
enum class ProcessState : std::uint8_t {
  kStarting = 0,
  kRunning = 1,
  kDegraded = 2,
  kStopping = 3,
  kFailed = 4,
};
inline constexpr std::uint8_t kMaxProcessState = 4;

/// Position / velocity / yaw / gimbal setpoint for one vehicle (IDL swarmtrack::msg::Setpoint).
struct SetpointPacket {
  Header header;                          ///< header.sender: who commands
  VehicleId vehicle = kInvalidVehicle;    ///< commanded vehicle (DDS key)
  std::uint64_t step = 0;                 ///< step the setpoint applies from
  Vec3 position = Vec3::Constant(kNaN);   ///< W, m; NaN = position not controlled
  Vec3 velocity = Vec3::Constant(kNaN);   ///< W, m/s; NaN = not controlled
  double yaw_rad = kNaN;                  ///< W, rad, (-pi, pi]; NaN = keep heading
  double yaw_rate_rad_s = kNaN;           ///< rad/s, CCW positive; NaN = not controlled
  /// Gimbal reference (control::Setpoint::look_at): the point the camera keeps on its optical
  /// axis, W, m; NaN = no gimbal reference.
  Vec2 look_at = Vec2::Constant(kNaN);
};

/// Liveness and health of one process (IDL swarmtrack::msg::Heartbeat); key (vehicle, process).
struct HeartbeatPacket {
  Header header;
  VehicleId vehicle = kInvalidVehicle;    ///< vehicle of the process; kWorldSender for the world
  ProcessKind process = ProcessKind::kTool;
  ProcessState state = ProcessState::kStarting;
  std::uint64_t uptime_ns = 0;            ///< since process start, wall clock, ns
  std::uint64_t last_step = kNoStep;      ///< last completed step; kNoStep = none yet
  std::uint64_t messages_sent = 0;
  std::uint64_t messages_received = 0;
  std::uint64_t messages_rejected = 0;
  std::uint64_t messages_dropped = 0;     ///< by radio emulation (range + loss)

  static constexpr std::uint64_t kNoStep = ~std::uint64_t{0};
};

/// Lockstep tick from the coordinator (IDL swarmtrack::msg::ClockTick); unkeyed.
struct ClockTickPacket {
  Header header;                          ///< header.sender = coordinator (kWorldSender)
  std::uint64_t step = 0;                 ///< step index k to compute now
  std::int64_t sim_time_ns = 0;           ///< simulation time of step k, ns
  std::int64_t step_period_ns = 0;        ///< simulation time between steps, ns, > 0
  bool realtime = false;                  ///< wall-clock mode: tick is informative only
  bool stop = false;                      ///< run over: exit cleanly
};

/// "I finished step k" from one process (IDL swarmtrack::msg::StepDone); key (vehicle, process).
struct StepDonePacket {
  Header header;
  VehicleId vehicle = kInvalidVehicle;
  ProcessKind process = ProcessKind::kTool;
  std::uint64_t step = 0;                 ///< completed step index
  std::int64_t compute_ns = -1;           ///< wall time spent on the step, ns; -1 unknown
};

inline constexpr std::size_t kMaxTruthTargets = 8;
inline constexpr std::size_t kMaxTruthVehicles = 64;

/// True state of one target (simulation only).
struct TargetTruth {
  std::uint32_t id = 0xFFFFFFFFU;
  Vec2 position = Vec2::Zero();           ///< W, m
  Vec2 velocity = Vec2::Zero();           ///< W, m/s
};

/// True state of one vehicle (simulation only).
struct VehicleTruth {
  VehicleId vehicle = kInvalidVehicle;
  Vec3 position = Vec3::Zero();           ///< W, m
  Vec3 velocity = Vec3::Zero();           ///< W, m/s
  double yaw_rad = 0.0;                   ///< W, rad
};

/// Simulated ground truth of one step, from the world only (IDL swarmtrack::msg::GroundTruth).
struct GroundTruthPacket {
  Header header;
  std::uint64_t step = 0;
  double sim_time_s = 0.0;
  std::uint8_t target_count = 0;          ///< used entries of targets, <= kMaxTruthTargets
  std::array<TargetTruth, kMaxTruthTargets> targets{};
  std::uint8_t vehicle_count = 0;         ///< used entries of vehicles, <= kMaxTruthVehicles
  std::array<VehicleTruth, kMaxTruthVehicles> vehicles{};
};

}  // namespace swarmtrack::transport
