#pragma once
/// Simulated flying-chameleon vehicle ("Fly it" of issue 4): the zenithal central camera and n
/// tracking cameras on rate-limited 3-DOF gimbals, pixel observations with Gaussian noise and
/// field of view, camera-to-target allocation (Hungarian, assignment.h), flat-earth geolocation
/// (geolocation.h) and positioning with a §4 strategy (positioning.h), once per period T_m.
///
/// Explicit state, steps as free functions of it. One step k of a vehicle is
///   1. SensingStep(truth at t_k, SensingState)  -> TargetReports (geolocated targets)
///   2. ControlStep(reports of every vehicle)     -> position setpoint for step k+1
///   3. AdvanceVehicle(setpoint, SensingState)    -> pose and gimbal joints at t_{k+1}
/// The services run 1+3 in swarmtrack-chameleon-sensing and 2 in swarmtrack-chameleon-control;
/// RunInProcess chains the same calls, so both give the same numbers for the same seed.
///
/// Simplifications (documented choices): the body stays level with zero yaw (a multirotor
/// holding heading), the camera attitude is known exactly (no IMU noise), target identities are
/// known (no data association), targets move on the ground plane z = 0.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "swarmtrack/chameleon/camera.h"
#include "swarmtrack/chameleon/gimbal.h"
#include "swarmtrack/chameleon/positioning.h"
#include "swarmtrack/core/random.h"
#include "swarmtrack/core/types.h"
#include "swarmtrack/target/target_motion.h"

namespace swarmtrack::chameleon {

/// Ground-truth motion of one target (the §5 scenario files): an ellipse run at constant angular
/// rate 2 pi mean_speed / perimeter, or a straight segment run back and forth at constant speed.
struct TargetTrajectory {
  /// Set: the target moves like the bearing-only world's target (closed-form kinds only: static,
  /// constant-velocity, figure-eight), so a chameleon and a bearing-only swarm can watch the same
  /// target from their own simulators (same position at the same simulation time).
  std::optional<target::MotionParams> motion;
  bool line = false;
  Vec2 center = Vec2::Zero(), semi_axes = Vec2::Ones();  ///< ellipse [m]
  double rotation_rad = 0.0, phase_rad = 0.0, omega_rad_s = 0.0;
  Vec2 from = Vec2::Zero(), to = Vec2::Zero();  ///< line [m]
  double speed_m_s = 0.0;                       ///< line speed, or the ellipse mean speed
  double focal_m = 0.05;  ///< focal length of the tracking camera that this target is paired with
  Vec3 At(double t_s) const;
};

/// One tracking camera: intrinsics and nodal point in the body frame.
struct TrackingCameraConfig {
  CameraIntrinsics intrinsics = CameraIntrinsics::WithFocal(0.05);
  Vec3 offset_b = Vec3::Zero();
};

/// Everything fixed about one chameleon vehicle and its run.
struct VehicleConfig {
  VehicleId vehicle = 0;
  std::uint64_t seed = 1;
  double dt_s = 0.5;                                   ///< T_m
  CameraIntrinsics central = CameraIntrinsics::WithFocal(0.002);  ///< wide zenithal camera
  Vec3 central_offset_b = Vec3(0.0, 0.0, -0.05);
  std::vector<TrackingCameraConfig> tracking;          ///< camera i is initially paired with target i
  double pixel_sigma = 1.0;                            ///< std-dev of pixel noise, both axes [pix]
  double gimbal_rate_rad_s = 1.5;                      ///< per-joint rate limit
  /// Allocation hysteresis [rad]: added to the verticality cost of every (camera, target) pair
  /// other than the current one, so that cameras do not hop between targets on noise.
  double switch_penalty_rad = 0.1;
  double max_speed_m_s = 5.0;                          ///< vehicle speed limit (kinematics)
  Vec3 initial_position = Vec3(0.0, 0.0, 55.0);        ///< ^wp_b at t_0
  /// Positioning: strategy and index parameters; base.targets is ignored, base.focal_m[j] is the
  /// focal length used for target j (the camera the scenario pairs it with).
  Strategy strategy = Strategy::kOptUniform;
  PositioningProblem base;

  bool IsValid(std::string* why) const;
};

/// A §5 scenario file plus the [chameleon] table (see scenarios/chameleon/experiment1.toml).
struct ChameleonScenario {
  std::string name;
  int steps = 200;
  std::vector<TargetTrajectory> targets;
  VehicleConfig vehicle;  ///< vehicle 0; tracking cameras built from the targets' focal lengths
  std::vector<Vec3> TruthAt(int step) const;
};

/// Parses a scenario TOML file through the scenarios' field reader (scenario/field_reader.h): the
/// scenario, or an error (code ErrorCode::kInvalidInput) whose message names the file, line and
/// field of every problem, one per line (an unknown key too). Never throws.
core::Result<ChameleonScenario> LoadChameleonScenario(const std::string& path);

/// State of one gimbal: joints now, joint command, tracked target (-1 = idle).
struct GimbalState {
  GimbalAngles joints;
  GimbalAngles command;
  int target = -1;
};

/// Where a target's estimate came from.
enum class EstimateSource : std::uint8_t { kNone = 0, kCentral = 1, kTracking = 2 };

/// What one vehicle knows about target j at one step.
struct TargetEstimate {
  EstimateSource source = EstimateSource::kNone;
  int camera = -1;                        ///< tracking camera index when source = kTracking
  Vec3 position = Vec3::Constant(kNaN);   ///< geolocated ^wp_t [m]
  double variance_m2 = kNaN;              ///< per-axis horizontal variance (first order) [m^2]
  bool valid() const { return source != EstimateSource::kNone; }
};

/// Explicit, copyable state of the simulated vehicle and its sensing chain.
struct SensingState {
  std::uint64_t step = 0;
  BodyPose pose;
  Vec3 velocity = Vec3::Zero();
  std::vector<GimbalState> gimbals;          ///< one per tracking camera
  std::vector<TargetEstimate> estimates;     ///< last step's, one per target
  std::vector<TargetEstimate> previous;      ///< the step before (velocity for aim prediction)
  Rng pixel_noise{0};
};

/// Initial state: body at initial_position, gimbals looking down, camera i on target i.
SensingState InitialSensingState(const VehicleConfig& config, std::size_t target_count);

/// Pixel of a world point in a camera; nullopt when behind the camera or outside the image.
std::optional<Eigen::Vector2d> ObservePixel(const CameraIntrinsics& cam, const Vec3& camera_w,
                                            const Mat3& c_prime_r_c, const Vec3& point_w);

/// Nodal point of tracking camera i / of the central camera in W.
Vec3 TrackingCameraPosition(const VehicleConfig& config, const SensingState& s, std::size_t i);
Vec3 CentralCameraPosition(const VehicleConfig& config, const SensingState& s);

/// Step 1: observes the true targets from the current pose and gimbals (noise from the state's
/// stream), geolocates (tracking camera if its target is in its FOV, else central camera, else
/// none), then allocates cameras for the next step (Hungarian on verticality + hysteresis).
/// Updates state->estimates / previous / gimbals[i].target. Returns the estimates.
std::vector<TargetEstimate> SensingStep(const VehicleConfig& config, const std::vector<Vec3>& truth,
                                        SensingState* state);

/// What one step's sensing achieved against the true targets: the figures the in-process run
/// records (StepRecord) and the sensing service writes per step (`--out` CSV), from one place.
struct SensingOutcome {
  int geolocated = 0;                    ///< targets with a valid estimate
  int tracking = 0;                      ///< of those, geolocated by a tracking camera
  double max_geolocation_error_m = 0.0;  ///< max over geolocated targets of |estimate - truth|, m
  MetricsSummary truth_metrics;          ///< §5 metrics of the vehicle at `position` on the true targets
};

/// Scores `estimates` (SensingStep's output at the step whose body position was `position`) against
/// `truth`, and the vehicle's position on the true targets (EvaluateTargets over config.base).
SensingOutcome EvaluateSensing(const VehicleConfig& config, const std::vector<Vec3>& truth, const Vec3& position,
                               const std::vector<TargetEstimate>& estimates);
/// EvaluateSensing's cheap part: the estimates' counts and error against `truth`, without the
/// metrics (truth_metrics left default), for a caller that needs no more (the sensing service
/// without --out): the metrics' target evaluation is most of a step's scoring.
SensingOutcome ScoreEstimates(const std::vector<Vec3>& truth, const std::vector<TargetEstimate>& estimates);

/// Step 3: moves the body towards the setpoint (speed limit), re-aims every gimbal at its
/// target's predicted position from the new pose and moves its joints towards that command by at
/// most gimbal_rate * dt per joint. A non-finite setpoint holds position. step += 1.
void AdvanceVehicle(const VehicleConfig& config, const Vec3& setpoint, SensingState* state);

/// A target estimate as it travels between vehicles (TargetEstimatePacket content), from a
/// chameleon (geolocation: isotropic variance, velocity unknown) or a bearing-only UAV (DKF
/// estimate: position, velocity and their full covariance).
struct TargetReport {
  VehicleId source = kInvalidVehicle;
  std::uint32_t target = 0;
  std::uint64_t step = 0;
  std::int64_t stamp_ns = 0;             ///< simulation time of the estimate
  Vec2 position = Vec2::Constant(kNaN);  ///< W, m (flat earth: z = 0)
  double variance_m2 = kNaN;             ///< max eigenvalue of position_covariance, m^2 (allocation, logs)
  Mat2 position_covariance = Mat2::Constant(kNaN);  ///< m^2, positive definite
  bool has_velocity = false;             ///< velocity and the cross terms below are meaningful
  Vec2 velocity = Vec2::Zero();          ///< W, m/s
  Mat2 position_velocity_covariance = Mat2::Zero();  ///< cov(p, v), m^2/s
  Mat2 velocity_covariance = Mat2::Zero();           ///< m^2/s^2
};

/// `report` moved to simulation time `stamp_ns` with its own velocity (constant velocity:
/// p + v dt, P_pp + dt (P_pv + P_pv^T) + dt^2 P_vv). A report without velocity is returned
/// unchanged for dt = 0 and as nullopt otherwise (its position at another time is unknown).
std::optional<TargetReport> PredictReport(const TargetReport& report, std::int64_t stamp_ns);

/// Per (source, target), the estimates of a peer that publishes at its own rate (a bearing-only
/// swarm at dt = 0.05 s, another chameleon at T_m), and the rule that makes their use
/// deterministic: a consumer at simulation time t uses, per (source, target), the newest report
/// stamped <= t, and only once the source has reached t (a report stamped >= t arrived: reliable
/// DDS delivers one writer's samples in order, so nothing older is still in flight).
class PeerReports {
 public:
  /// Keeps `r` (bounded: the newest `depth` per key).
  void Add(const TargetReport& r);
  /// True once (source, target) has a report stamped >= stamp_ns.
  bool Reached(VehicleId source, std::uint32_t target, std::int64_t stamp_ns) const;
  /// Newest report of (source, target) stamped <= stamp_ns, predicted to stamp_ns (PredictReport);
  /// drops the older ones (steps only move forward).
  std::optional<TargetReport> At(VehicleId source, std::uint32_t target, std::int64_t stamp_ns);

 private:
  std::map<std::pair<VehicleId, std::uint32_t>, std::map<std::int64_t, TargetReport>> reports_;
  std::size_t depth_ = 256;
};

/// Reports of one vehicle's valid estimates (stamp = step * dt_s).
std::vector<TargetReport> ToReports(VehicleId vehicle, std::uint64_t step, double dt_s,
                                    const std::vector<TargetEstimate>& estimates);

struct ControlState {
  Vec3 previous = Vec3::Constant(kNaN);  ///< last setpoint (warm start / hold)
};

struct ControlOutput {
  Vec3 setpoint = Vec3::Constant(kNaN);
  PositioningResult result;
  std::vector<int> targets_used;  ///< target indices in the problem
};

/// Step 2: fuses the reports per target (inverse variance, in (source, order) order; a single
/// report is used as is), solves the positioning problem over the targets that have one, warm
/// started from the previous setpoint. No target or a failed solve holds the previous setpoint
/// (initial_position before the first solution), so the setpoint is always finite.
ControlOutput ControlStep(const VehicleConfig& config, std::size_t target_count,
                          const std::vector<TargetReport>& reports, ControlState* state);

/// One step of an in-process run.
struct StepRecord {
  std::uint64_t step = 0;
  Vec3 position = Vec3::Zero();     ///< true body position at t_k
  Vec3 setpoint = Vec3::Zero();     ///< control output for t_{k+1}
  double index = kNaN;              ///< strategy index on the estimated targets
  int geolocated = 0;               ///< targets with an estimate
  double max_geolocation_error_m = 0.0;
  MetricsSummary truth_metrics;     ///< §5 metrics at position on the true targets
};

/// Chains SensingStep, ControlStep, AdvanceVehicle for `steps` steps (one vehicle).
std::vector<StepRecord> RunInProcess(const ChameleonScenario& scenario, int steps);

/// Several chameleons over the scenario's targets, each fusing every other's estimates of every
/// target at the same step (what the services do with --peers listing all the others). One
/// record list per vehicle, in the order of `vehicles`.
std::vector<std::vector<StepRecord>> RunInProcessTeam(const ChameleonScenario& scenario,
                                                      const std::vector<VehicleConfig>& vehicles, int steps);

}  // namespace swarmtrack::chameleon
