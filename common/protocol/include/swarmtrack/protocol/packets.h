#pragma once
/// Vendor-neutral messages exchanged between vehicles and between a vehicle's processes.
///
/// These plain structs are what the algorithms produce and consume. The in-process simulator hands
/// them around directly; the DDS services convert them to and from the IDL types in idl/ (which
/// mirror them field for field) at the transport boundary. Units and frames are stated per field;
/// the world frame W is x east, y north, z up, origin at the scenario origin.

#include <array>
#include <cmath>
#include <cstdint>
#include <string>

#include "swarmtrack/core/types.h"

namespace swarmtrack::protocol {

/// Largest consensus payload: hybrid consensus on information for a 4-state filter carries the prior
/// information (10 unique entries of a symmetric 4x4 + 4), the innovation information (10 + 4) and
/// the ratio-consensus weight (1) = 29 doubles.
inline constexpr std::size_t kMaxConsensusMass = 32;

/// Common header of every message.
struct Header {
  VehicleId sender = kInvalidVehicle;  ///< sending vehicle (or kWorldSender for the world process)
  std::uint64_t sequence = 0;          ///< per-writer counter, starts at 1, +1 per sample
  std::int64_t stamp_ns = 0;           ///< simulation time of the step, k * dt, ns; in real time too (wall time: the DDS source timestamp)
};

inline constexpr VehicleId kWorldSender = 0xFFFF0000U;

/// Which of the per-step exchanges a consensus packet belongs to.
enum class Exchange : std::uint8_t {
  kMeasurementWls = 0,  ///< WLS on the centre measurements m_i (tracking step 2, or static rounds)
  kFilter = 1,          ///< distributed Kalman filter exchange (tracking step 3)
  kEstimateWls = 2,     ///< WLS on the filter estimates (tracking step 4)
};

/// One vehicle's contribution to one consensus round.
///
/// `mass` holds running sums of the sender's consensus state since the start of the step (robust
/// ratio consensus): a receiver takes the difference to the last running sum it saw from this
/// sender in this (step, exchange), so a lost packet only delays mass and never destroys it.
struct ConsensusPacket {
  Header header;
  std::uint64_t step = 0;        ///< time-step index k (lockstep) or epoch counter (real time)
  Exchange exchange = Exchange::kMeasurementWls;
  std::uint8_t round = 0;        ///< consensus round within (step, exchange), 0-based
  Vec3 sender_position = Vec3::Constant(kNaN);  ///< sender's GPS position, W, m (radio range)
  std::uint16_t degree = 0;      ///< number of neighbours the sender split its mass over
  std::uint8_t mass_size = 0;    ///< used entries of mass
  std::array<double, kMaxConsensusMass> mass{};  ///< running sums (layout defined by the exchange)
  /// Sender's CLOCK_MONOTONIC (std::chrono::steady_clock on Linux) when it wrote the packet, ns; 0
  /// unknown. Comparable only between processes of one host: the receiver's round latency measured
  /// from the last peer's write, apart from skew. Not used by the algorithm.
  std::int64_t send_mono_ns = 0;
};

/// Flight mode a vehicle reports.
enum class FlightMode : std::uint8_t {
  kPatrol = 0,      ///< searching: random point-to-point patrol
  kApproach = 1,    ///< has a centre estimate, static WLS stage
  kTrack = 2,       ///< on its orbit, tracking stage (DKF)
};

/// A vehicle's own state as broadcast to neighbours (orbit spacing, radio range, rendezvous).
struct VehicleStatePacket {
  Header header;
  std::uint64_t step = 0;
  Vec3 position = Vec3::Constant(kNaN);   ///< GPS position, W, m
  Vec3 velocity = Vec3::Constant(kNaN);   ///< W, m/s
  double yaw_rad = kNaN;                  ///< magnetometer heading of the camera axis, W, rad, (-pi, pi]
  FlightMode mode = FlightMode::kPatrol;
  bool has_centre = false;                ///< orbit centre below is valid
  Vec2 orbit_centre = Vec2::Constant(kNaN);  ///< W, m; NaN when has_centre is false
};

/// What a vehicle's camera, magnetometer and GPS gave at one step (sensing -> estimator), or the
/// state of one gimballed chameleon camera (chameleon/wire.h). A camera without a gimbal (the
/// bearing-only UAVs) leaves the three gimbal_* fields NaN and must give yaw_rad (and bearing_rad
/// when the target is visible); a gimballed camera gives all three joints and leaves yaw_rad and
/// bearing_rad NaN where it does not measure them. Bounds: protocol/bounds.h.
struct ObservationPacket {
  Header header;
  std::uint64_t step = 0;
  bool target_visible = false;       ///< target inside the FOV (range <= R_max, |eta| <= eta_max)
  double bearing_rad = kNaN;         ///< eta_i, camera frame, CCW positive, rad, [-pi/2, pi/2]; NaN if not visible
  double yaw_rad = kNaN;             ///< measured camera heading, W, rad, (-pi, pi]; NaN only with a gimbal
  Vec3 gps_position = Vec3::Constant(kNaN);  ///< measured vehicle (chameleons: camera nodal point) position, W, m
  /// Gimbal joint angles relative to the airframe (chameleon/gimbal.h: ^bR_c = Rot_x(pi)
  /// Rot_z(yaw) Rot_y(roll) Rot_x(pitch)), rad, [-pi, pi]; all NaN for a camera without a gimbal.
  double gimbal_yaw_rad = kNaN;    ///< psi_j, about z
  double gimbal_roll_rad = kNaN;   ///< phi_j, about the new y
  double gimbal_pitch_rad = kNaN;  ///< gamma_j, about the resulting x

  /// True when any gimbal_* field is set (IsValid then requires all three).
  bool HasGimbal() const {
    return !std::isnan(gimbal_yaw_rad) || !std::isnan(gimbal_roll_rad) || !std::isnan(gimbal_pitch_rad);
  }
};

/// Largest target id + 1 a TargetEstimatePacket may carry.
inline constexpr std::uint32_t kMaxTargets = 64;

/// A vehicle's estimate of one target (estimator -> control, and shared between vehicles of any
/// kind). One DDS instance per (sender, target).
struct TargetEstimatePacket {
  Header header;
  std::uint32_t target = 0;  ///< target id, < kMaxTargets: the world's GroundTruth id; chameleons: scenario order
  std::uint64_t step = 0;
  bool valid = false;                        ///< false while the vehicle has no estimate
  FlightMode stage = FlightMode::kPatrol;    ///< kApproach: static WLS; kTrack: DKF
  Vec2 position = Vec2::Constant(kNaN);      ///< target position p_hat, W, m
  Vec2 velocity = Vec2::Constant(kNaN);      ///< target velocity, W, m/s (0 in approach stage)
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Constant(kNaN);  ///< of [p; v], m^2, m^2/s^2
};

/// Checks a packet that arrived from outside the process. Returns false and a reason on NaN,
/// out-of-range values or inconsistent sizes.
bool IsValid(const ConsensusPacket& p, std::string* why);
bool IsValid(const VehicleStatePacket& p, std::string* why);
bool IsValid(const ObservationPacket& p, std::string* why);
bool IsValid(const TargetEstimatePacket& p, std::string* why);

}  // namespace swarmtrack::protocol
