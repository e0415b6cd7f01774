#pragma once
/// The viewpoint MPC of §IV on Ceres: one drone, horizon N steps of Δt, single shooting (the inputs
/// u_0..u_{N-1}, piecewise linear between knots, are the unknowns and the states follow from the
/// model in drone_model.h, so the dynamics (7c) hold exactly), input bounds (7e) as Ceres parameter
/// bounds on the knots, and the cost (7a) as
/// the weighted sum of squares of Ĵ^k = [J, u, x_ref - x, S] at k = 1..N (Q_f = terminal_factor² Q at
/// k = N), differentiated by Ceres' automatic differentiation.
///
/// Ĵ^k per step, each entry a residual r with weight w (Q = diag(w²)):
/// - during a shot: c_image (3: r_d/|r_d| - r̂_ct^c), c_scale (1: |r_ct| - ρ), c_angle (3:
///   -r_ct/|r_ct| - α_d), c_occlusion (1 per obstacle: max(0, d_v)); no reference-path error;
/// - between shots: c_image and the reference-path error (3: x_ref - p); no scale, angle, occlusion;
/// - always: inputs (roll, pitch, yaw rate, vertical speed; the gimbal angles are free), input
///   changes u_k - u_{k-1} of the same four (smoothness; u_{-1} is the input applied last), and the
///   slacks S of the state limits and clearances, each a hinge max(0, violation): horizontal speed
///   over max_speed_mps, altitude outside [min, max], obstacle clearance (the ellipsoid scaled by
///   1 + margin / (smallest semi-axis) from its centre, which contains the ellipsoid grown by the
///   margin in every direction), and the distance to every other drone's predicted position at the
///   same step below the safety radius. Ceres has no inequality constraints: these slacks are the
///   paper's collision slack S with a large weight (soft constraints, as in §IV's [12], [32]).
///
/// Budget: lockstep and in-process runs cut the solve by iterations (deterministic), real-time runs
/// by wall clock (the paper takes the iterate after 40 ms). A cut is reported (kBudgetCut) and its
/// iterate is used, as in the paper.

#include <array>
#include <string>
#include <vector>

#include "swarmtrack/videography/drone_model.h"
#include "swarmtrack/videography/ellipsoid.h"
#include "swarmtrack/videography/shot.h"

namespace swarmtrack::videography {

using DroneState = std::array<double, kDroneStates>;  ///< see drone_model.h
using DroneInput = std::array<double, kDroneInputs>;  ///< see drone_model.h

/// Weights w of Ĵ (Q = diag(w²)); units make each w r dimensionless.
struct MpcWeights {
  double image = 3.0;            ///< c_image (dimensionless)
  double scale = 1.0;            ///< c_scale, 1/m
  double angle = 3.0;            ///< c_angle (dimensionless)
  double occlusion = 10.0;       ///< max(0, d_v) (unit-sphere units)
  double reference = 1.0;        ///< reference-path error between shots, 1/m
  double tilt = 0.5;             ///< roll and pitch, 1/rad
  double yaw_rate = 0.2;         ///< s/rad
  double vz = 0.3;               ///< s/m
  double input_change = 1.0;     ///< on the change of the four inputs above per step (same units)
  double speed_limit = 30.0;     ///< hinge of the horizontal speed over its limit, s/m
  double altitude = 30.0;        ///< hinge of the altitude outside its band, 1/m
  double obstacle = 60.0;        ///< hinge of the obstacle clearance (level units)
  double collision = 60.0;       ///< hinge of the drone-drone distance below the safety radius, 1/m
  double terminal_factor = 2.0;  ///< Q_f = terminal_factor² Q at k = N

  bool IsValid(std::string* why) const;
};

struct MpcParams {
  int horizon = 20;   ///< N, in [2, 60]
  double dt_s = 0.1;  ///< Δt, s, in (0, 1]
  /// The inputs are piecewise linear in time (as the paper's collocation, [29]) with a knot every
  /// this many steps, in [1, N]: N = 20 with 2 has 11 knots x 6 = 66 unknowns instead of 120.
  int input_knot_steps = 2;
  DroneModelParams model;
  MpcWeights weights;
  double obstacle_margin_m = 0.5;  ///< clearance kept from each ellipsoid, m, >= 0
  double safety_radius_m = 1.0;    ///< distance kept from other drones' predictions, m, >= 0
  int max_iterations = 15;         ///< iteration budget per step (lockstep, in-process), >= 1
  double max_wall_s = 0.0;         ///< wall-clock budget per step (real time; 0 = none), s, >= 0
  bool warm_start = true;          ///< start from the shifted previous solution

  bool IsValid(std::string* why) const;
};

/// What the MPC needs to know at step k = 1..N (time k Δt after now).
struct MpcStepReference {
  bool in_shot = false;             ///< shot costs (true) or reference-path error (false)
  Shot shot;                        ///< θ, ψ, ρ, C_x, C_y (C_x, C_y also between shots, for c_image)
  Vec3 reference = Vec3::Zero();    ///< x_ref between shots, world, m
  Vec3 target = Vec3::Zero();       ///< predicted target position, world, m
  double target_heading_rad = 0.0;  ///< predicted target heading ψ_t, rad
};

struct MpcRequest {
  DroneState x0{};                                    ///< current state (7b)
  DroneInput u_prev{};                                ///< input applied last (for the input-change cost)
  std::vector<MpcStepReference> steps;                ///< size N
  const std::vector<Ellipsoid>* obstacles = nullptr;  ///< may be null (no obstacles)
  /// Other drones' predicted positions, each of size N and aligned with `steps` (the caller shifts
  /// a prediction received late and holds its last point).
  std::vector<std::vector<Vec3>> others;

  /// False with the offending field named (sizes, non-finite numbers, shot fields).
  bool IsValid(int horizon, std::string* why) const;
};

enum class MpcStatus {
  kConverged,     ///< Ceres converged within the budget
  kBudgetCut,     ///< the iteration or wall-clock budget ended it; the iterate is used
  kFailed,        ///< numerical failure; `inputs` hold the warm start (a safe fallback)
  kInvalidInput,  ///< the request failed IsValid; `message` says why; inputs hover
};
const char* ToString(MpcStatus s);

struct MpcResult {
  MpcStatus status = MpcStatus::kInvalidInput;
  std::vector<DroneInput> inputs;  ///< u_0..u_{N-1}; apply inputs[0]
  std::vector<DroneState> states;  ///< x_0..x_N predicted with them (what the drone publishes)
  double initial_cost = 0.0;       ///< (7a) at the warm start
  double cost = 0.0;               ///< (7a) at the result
  int iterations = 0;
  double solve_time_s = 0.0;  ///< wall time of the solve, s
  std::string message;        ///< Ceres' or the validation's message
};

/// Σ of the squared weighted residuals (7a) of `inputs` (size N) for `request`: the tests' check.
double MpcCost(const MpcParams& params, const MpcRequest& request, const std::vector<DroneInput>& inputs);

/// How MpcLinearize differentiates: per step, chained through the state's sensitivity (what the
/// solver uses), or by automatic differentiation over the whole horizon (the reference).
enum class MpcJacobianMethod { kChained, kWholeHorizonAutodiff };

/// The term of Ĵ a residual row belongs to (see the file comment).
enum class MpcTerm {
  kImage,
  kScale,
  kAngle,
  kOcclusion,
  kReference,
  kInput,
  kInputChange,
  kSpeed,
  kAltitude,
  kClearance,
  kCollision
};
/// Where a residual row comes from. Rows whose weight is zero for the request (the shot's terms
/// between shots, the reference path during a shot, a zero weight) are left out of the problem.
/// The inputs' rows (inputs and their changes, linear in the knots) are given to the solver in
/// their exact square-root form (4 K + 1 rows instead of 8 N, same cost and Gauss-Newton model).
struct MpcRowInfo {
  int step = 0;  ///< k - 1 (0 .. N-1); -1 for the inputs' rows over the whole horizon
  MpcTerm term = MpcTerm::kImage;
};

/// The residuals of (7a) and their Jacobian with respect to the input knots.
struct MpcLinearization {
  int rows = 0;                      ///< the rows of the problem (those not identically zero)
  int cols = 0;                      ///< 6 x knots (MpcParams::input_knot_steps)
  std::vector<double> residuals;     ///< size rows (weighted, as Ceres sees them)
  std::vector<double> jacobian;      ///< rows x cols, row-major
  std::vector<MpcRowInfo> row_info;  ///< size rows
};
/// Linearises (7a) at `knots` (6 per knot, knot j at step j x input_knot_steps): the tests' check
/// of the solver's Jacobian. False if the parameters, the request or the size of `knots` is bad.
bool MpcLinearize(const MpcParams& params, const MpcRequest& request, const std::vector<double>& knots,
                  MpcJacobianMethod method, MpcLinearization* out);

/// Predicts a ground target with constant speed and yaw rate in its body frame (§IV: "constant
/// linear and angular velocity in the target's body frame"): positions and headings at k Δt,
/// k = 1..n.
void PredictTarget(const Vec3& position, double heading_rad, double speed_mps, double yaw_rate_rps, int n, double dt_s,
                   std::vector<Vec3>* positions, std::vector<double>* headings);

/// One drone's MPC; keeps the previous solution for the warm start.
class ViewpointMpc {
 public:
  explicit ViewpointMpc(const MpcParams& params) : params_(params) {}
  const MpcParams& params() const { return params_; }

  /// Solves (7) for `request`. Never throws; see MpcResult::status.
  MpcResult Solve(const MpcRequest& request);
  /// Forgets the previous solution (the next solve starts cold).
  void Reset() { previous_.clear(); }

 private:
  std::vector<DroneInput> InitialGuess(const MpcRequest& request) const;
  MpcParams params_;
  std::vector<DroneInput> previous_;
};

}  // namespace swarmtrack::videography
