#pragma once
/// The pieces of a videography flight as step classes with explicit state and no I/O, shared by the
/// in-process flight (flight.h, FlyTrial) and the distributed services (swarmtrack-videography-world,
/// -drone, -planner), so the two cannot drift:
/// - TargetTruth: the car's lap as the world knows it, and the state the drones sense (motion
///   capture, §IV: position, heading, speed and yaw rate);
/// - DroneSchedule: one drone's assigned shots with the window of x̃ it flies (what the planner
///   publishes; the rest of the plan stays with the planner);
/// - DroneControl: one drone's MPC step from the sensed target and the peers' last predictions
///   (each shifted to the current step: §IV's asynchronous scheme), and its plant (the same model,
///   drone_model.h);
/// - FlightMetrics: the report (viewpoint errors per shot, occlusion, separations, MPC statistics)
///   from what every step produced.

#include <cstdint>
#include <string>
#include <vector>

#include "swarmtrack/videography/flight.h"
#include "swarmtrack/videography/mpc.h"
#include "swarmtrack/videography/planner.h"
#include "swarmtrack/videography/roadmap.h"

namespace swarmtrack::videography {

/// The target as the drones sense it at one instant (the paper's motion capture).
struct TargetState {
  double t_s = 0.0;              ///< time since the lap start, s
  Vec3 position = Vec3::Zero();  ///< W, m
  double heading_rad = 0.0;      ///< ψ_t, W, rad
  double speed_mps = 0.0;        ///< m/s, >= 0
  double yaw_rate_rad_s = 0.0;   ///< rad/s, CCW positive
};

/// What a drone's sensing hands its control at one step (§IV): the target as measured at t_k and
/// its prediction over the MPC's horizon with constant speed and yaw rate in its body frame
/// (PredictTarget, mpc.h), the inputs of the control step's cost.
struct TargetPrediction {
  std::uint64_t step = 0;        ///< control step k
  TargetState measured;          ///< the target at t_k (measured.t_s = t_k)
  std::vector<Vec3> positions;   ///< at t_{k+1}..t_{k+N}, W, m
  std::vector<double> headings;  ///< at t_{k+1}..t_{k+N}, W, rad
};

/// One drone's sensing of the target: from the measured state at each step, the prediction its
/// control uses. A pure step (no memory between steps: the motion capture gives speed and yaw rate),
/// the same in FlyTrial and in swarmtrack-videography-sensing, so the two give the same bits.
class TargetSensing {
 public:
  /// `mpc` gives the horizon N (>= 1) and the period dt (s, > 0).
  explicit TargetSensing(const MpcParams& mpc) : horizon_(mpc.horizon), dt_s_(mpc.dt_s) {}
  int horizon() const { return horizon_; }
  /// The prediction of step k from the target measured at t_k.
  TargetPrediction Step(std::uint64_t k, const TargetState& measured) const;

 private:
  int horizon_;
  double dt_s_;
};

/// The car's ground truth at any time (linear interpolation of its lap), and its sensed state:
/// speed and yaw rate over the grid interval around the time (the estimate a tracker would give).
class TargetTruth {
 public:
  explicit TargetTruth(Trajectory lap);
  const Trajectory& lap() const { return lap_; }
  Vec3 Position(double t_s) const;
  double Heading(double t_s) const;
  double Speed(double t_s) const;
  double YawRate(double t_s) const;
  TargetState At(double t_s) const;

 private:
  Trajectory lap_;
  std::vector<double> heading_;
  std::vector<Vec3> pos_;
};

/// One assigned shot of one drone and the part of x̃ (the shot's reference, on the lap's grid) that
/// the drone needs: grid indices [first, first + reference.size()), which covers the shot's
/// window [floor(start / dt), floor(end / dt) + 1] (clamped to the grid).
struct ScheduledShot {
  std::size_t shot = 0;  ///< 0-based shot index of the scenario
  double start_s = 0.0, end_s = 0.0;
  double shot_cost = 0.0, transition_cost = 0.0;  ///< H_shot, H_trans (for the report)
  std::size_t first = 0;                          ///< grid index of reference[0]
  std::vector<Vec3> reference;                    ///< x̃, W, m
  /// The reference path from x̃ at the previous shot's end to x̃ at this shot's start (both exact),
  /// W, m: the PRM path of PlanTransitions. Empty: the straight segment (the first shot, or a
  /// schedule whose transitions were not planned).
  std::vector<Vec3> approach;
};

/// A drone's shots in time order and the lap grid their references live on.
struct DroneSchedule {
  int drone = 0;              ///< 0-based
  double grid_dt_s = 0.5;     ///< the lap grid's period, s
  std::size_t grid_size = 0;  ///< points on the lap grid
  std::vector<ScheduledShot> shots;
  /// False with a reason: grid, windows (start < end, inside the grid, in time order), reference
  /// windows that do not cover the shot or hold non-finite points.
  bool IsValid(std::size_t scenario_shots, std::string* why) const;
};

/// The schedule of `drone` in `plan` (which must hold an assignment): its shots sorted by start.
DroneSchedule ScheduleOf(const Plan& plan, int drone);

/// What a drone does at time t: film a shot, or fly the reference towards the next one.
struct ScheduleMode {
  bool in_shot = false;
  std::size_t leg = 0;   ///< index into DroneSchedule::shots of `shot`
  std::size_t shot = 0;  ///< the shot filmed, or the next one (for C_x, C_y) between shots
  Vec3 reference = Vec3::Zero();
};
/// Between shots the reference is the next shot's `approach` (the PRM path; the straight segment
/// from x̃ at one shot's end to x̃ at the next one's start when it has none), traversed at constant
/// speed along its length in the time between the shots (before the first: x̃ at its start; after
/// the last: x̃ at its end). Requires a valid schedule with at least one shot.
ScheduleMode ModeAt(const DroneSchedule& s, double t_s);

/// x̃ of a scheduled shot at t_s (within its reference window), W, m.
Vec3 ShotReferenceAt(const DroneSchedule& s, const ScheduledShot& l, double t_s);

/// The roadmap of a scenario (roadmap.h): the flight volume is the car's figure eight widened by
/// the largest shot distance ρ plus 1 m, between the drone model's altitude limits; clearance
/// mpc.obstacle_margin_m; planner.roadmap_milestones milestones; the seed derived from the
/// scenario's. A function of the scenario only, so every process that loads the same scenario
/// builds the same roadmap.
RoadmapParams RoadmapParamsOf(const VideographyScenario& s);

/// Plans every transition of `schedule` on `map` (fills `approach` of each shot but the first):
/// the roadmap path between x̃ at one shot's end and x̃ at the next one's start. An end within the
/// clearance of an obstacle (x̃ is cast up to the obstacles, so it may touch one, and interpolated
/// across an occlusion's edge it may even lie inside) is first taken straight out of it
/// (Roadmap::Exit) and the path starts or ends with that leg. An error (ErrorCode::kNoPath) saying
/// which drone and shots and why (an end inside an obstacle, no path), the schedule untouched.
core::Status PlanTransitions(const Roadmap& map, DroneSchedule* schedule);

/// The latest predicted trajectory heard from another drone: positions x_{step+1}..x_{step+N}.
struct PeerPrediction {
  int drone = -1;
  std::uint64_t step = 0;
  std::vector<Vec3> positions;  ///< W, m; empty = nothing heard yet
};
/// `p` seen from control step `now` (>= p.step + 1): the points from now + 1 on, the last point
/// held (a prediction `now - p.step` steps old is shifted by that many steps).
std::vector<Vec3> ShiftedTo(const PeerPrediction& p, std::uint64_t now, std::size_t horizon);

/// What a drone keeps of its peers' predictions (§IV, asynchronous): per peer the newest 64 steps.
/// Control step k uses each peer's prediction of step k-1 (in lockstep it always exists before step
/// k starts), else, when that one is late or lost, the newest one before k (ShiftedTo shifts it by
/// its age); a peer never heard of is left out.
class PeerPredictions {
 public:
  PeerPredictions(int self, int drones) : self_(self), heard_(static_cast<std::size_t>(std::max(0, drones))) {}
  /// A peer's prediction (its own, out-of-range drones and empty ones are ignored).
  void Add(PeerPrediction p);
  /// Every peer's prediction of step k-1 is here (always true for k = 0).
  bool Complete(std::uint64_t k) const;
  /// The predictions control step k uses, in drone order; `late` (if not null) gets the number of
  /// peers whose prediction of k-1 is missing (k > 0).
  std::vector<PeerPrediction> For(std::uint64_t k, std::uint64_t* late) const;

 private:
  int self_;
  std::vector<std::vector<PeerPrediction>> heard_;  ///< per drone, by step ascending
};

/// What one control step produced (the drone publishes it: state, input, prediction).
struct DroneStepOutput {
  std::uint64_t step = 0;
  DroneState state{};  ///< x_k, before the step's input
  DroneInput input{};  ///< u_k applied over [t_k, t_k+1)
  MpcStatus status = MpcStatus::kConverged;
  int iterations = 0;
  double solve_ms = 0.0;         ///< wall time of the solve, ms
  double solve_cpu_ms = 0.0;     ///< thread CPU time of the solve, ms
  std::vector<Vec3> prediction;  ///< x_{k+1}..x_{k+N}, W, m
};

/// One drone: its MPC (warm-started step to step), its input memory and its plant. Starts
/// hovering at x̃ of its first shot at the shot's start (clamped to the altitude band), facing
/// the target's position at t = 0.
class DroneControl {
 public:
  /// `schedule` must be valid (DroneSchedule::IsValid); `target0` is the target at t = 0.
  DroneControl(const VideographyScenario& s, const MpcParams& mpc, DroneSchedule schedule, const Vec3& target0);
  int drone() const { return schedule_.drone; }
  const DroneSchedule& schedule() const { return schedule_; }
  const DroneState& state() const { return x_; }
  /// Control step k at t_k = k dt: the MPC with the sensing's prediction of the target
  /// (TargetSensing::Step of step k; its horizon must be the MPC's, else std::invalid_argument) and
  /// `peers` (each ShiftedTo k; peers that sent nothing yet are left out; its own entry, if any, is
  /// ignored), then the plant advances to t_{k+1}.
  DroneStepOutput Step(std::uint64_t k, const TargetPrediction& target, const std::vector<PeerPrediction>& peers);
  /// The same with the measured target, predicted here (TargetSensing of the MPC's parameters).
  DroneStepOutput Step(std::uint64_t k, const TargetState& target, const std::vector<PeerPrediction>& peers);
  /// The output of the last step (no control: only the state x_k is meaningful).
  DroneStepOutput Final(std::uint64_t k) const;

 private:
  const VideographyScenario& s_;
  MpcParams mp_;
  DroneSchedule schedule_;
  ViewpointMpc mpc_;
  DroneState x_{};
  DroneInput u_{};
  Vec3 hover_ = Vec3::Zero();  ///< the start point (the reference of a drone without shots)
};

/// The flight's report, fed once per step with the target's truth and every drone's state x_k
/// (before control), and with every solve's statistics.
/// The viewpoint a camera at `drone` (W, m) achieves on a target at `target` (W, m) heading
/// `heading_rad`: ψ = azimuth of drone - target relative to the heading, wrapped to (-180, 180] deg;
/// θ = its elevation, deg; ρ = its length, m. What FlightMetrics measures and the recordings show.
void AchievedViewpoint(const Vec3& drone, const Vec3& target, double heading_rad, double* psi_deg,
                       double* theta_deg, double* rho_m);

class FlightMetrics {
 public:
  /// `schedules` per drone (index = drone); `assignment` orders the report.
  FlightMetrics(const VideographyScenario& s, std::vector<DroneSchedule> schedules, bool keep_trace);
  /// The metrics at t_k: drones[d] is drone d's state x_k.
  void Observe(double t_s, const Vec3& target, double target_heading_rad, const std::vector<DroneState>& drones);
  void AddSolve(const DroneStepOutput& o);
  /// Fills everything of `out` but wall_s and target.
  void Finish(TrialResult* out) const;

 private:
  struct Acc {
    double psi = 0, theta = 0, rho = 0;
    int occluded = 0, steps = 0;
  };
  const VideographyScenario& s_;
  std::vector<DroneSchedule> schedules_;
  bool keep_trace_;
  std::vector<std::vector<Acc>> acc_;  ///< per drone, per scheduled shot
  double min_sep_, min_clear_;
  std::vector<double> solve_ms_, solve_cpu_ms_;
  int cuts_ = 0, failures_ = 0, solves_ = 0;
  std::vector<std::vector<FlightSample>> trace_;
};

/// Per control step and drone, the drone's position and viewpoint in full precision (%.17g), one
/// line per (step, drone): what the equivalence tests compare byte for byte.
std::string TraceCsv(const TrialResult& r);

/// Every field of `r` a report over trials is computed from (shots, separations, every solve's
/// wall and CPU time, cuts, failures, solves, wall_s; not the trace nor the target's lap), as text
/// with every double in %.17g, so ParseTrialSummary gives back the same bits: how a distributed
/// trial (the world process) hands its result to `swarmtrack launch --runs K`.
std::string TrialSummaryText(const TrialResult& r);
/// The inverse of TrialSummaryText (trace and target left empty). An error (ErrorCode::kMalformed)
/// naming the line and what is wrong with it when the text is not one.
core::Result<TrialResult> ParseTrialSummary(const std::string& text);

}  // namespace swarmtrack::videography
