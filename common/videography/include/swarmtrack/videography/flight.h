#pragma once
/// The in-process videography flight (§V's trials): the planner's assignment (Algorithm 1), then
/// every drone's viewpoint MPC (mpc.h) in closed loop on the same model (drone_model.h), the target
/// driving a fresh lap of the car model. Deterministic for a seed: the MPC's budget is counted in
/// iterations, and the drones exchange predicted trajectories as in §IV's asynchronous scheme: at
/// each control step every drone uses the predictions the others published at the previous step
/// (shifted by one step, the last point held), so no drone waits for another and the order in
/// which they are solved does not matter.
///
/// Reference between shots: the PRM* path (roadmap.h, flight_steps.h PlanTransitions) from x̃ at
/// the end of one shot to x̃ at the start of the next, clear of every obstacle by the MPC's margin,
/// traversed at constant speed in the time between them (before the first shot: x̃ at its start;
/// after the last: x̃ at its end).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "swarmtrack/videography/mpc.h"
#include "swarmtrack/videography/planner.h"

namespace swarmtrack::videography {

struct TargetState;      // flight_steps.h
struct DroneStepOutput;  // flight_steps.h

/// What control step `step` of FlyTrial produced, for an observer (e.g. a recording that writes the
/// messages the distributed services would exchange): the sensed target at t_k and every drone's
/// output. At the last step (step == steps) no drone solves: each output is DroneControl::Final.
struct FlightStepView {
  std::uint64_t step = 0;   ///< k
  std::uint64_t steps = 0;  ///< the last step's index (the flight has steps + 1 observations)
  double t_s = 0.0;         ///< t_k = k dt, s
  const TargetState* target = nullptr;                ///< the target as sensed at t_k
  const std::vector<DroneStepOutput>* outputs = nullptr;  ///< per drone (index = drone)
};

struct FlightParams {
  MpcParams mpc;  ///< its dt_s is also the control period
  /// Index of the first trial lap of the car model (the warm-up laps are 0..warmup_laps-1; trial k
  /// drives lap trial_lap_offset + k of the same seeded stream).
  std::uint64_t trial_lap_offset = 1000;
  double duration_s = 0.0;  ///< fly only the first this many seconds of the lap (0 = all of it), s, >= 0
  /// Called once per control step, after every drone stepped (empty: none). Observes only: the
  /// flight is the same with or without it.
  std::function<void(const FlightStepView&)> on_step;
  /// Each drone's control step on its own thread (they are independent within a step: each uses
  /// what the others published at the previous one). The results are the same bits as in turn;
  /// only the wall time differs.
  bool parallel_drones = true;
  bool IsValid(std::string* why) const;
};

/// One assigned shot as flown in one trial: mean absolute errors of the achieved viewpoint against
/// the shot's (ψ, θ, ρ) over the shot's control steps, and the occluded fraction (the segment
/// camera-target meets an obstacle).
struct ShotOutcome {
  std::size_t shot = 0;  ///< 0-based
  int drone = 0;         ///< 0-based
  double start_s = 0.0, end_s = 0.0;
  double psi_error_deg = 0.0, theta_error_deg = 0.0, rho_error_m = 0.0;
  double occluded_fraction = 0.0;
  int steps = 0;  ///< control steps flown in the shot (0: the flight ended before it)
};

/// Per control step and drone (for the figures).
struct FlightSample {
  double t_s = 0.0;
  Vec3 position = Vec3::Zero();
  double psi_deg = 0.0, theta_deg = 0.0, rho_m = 0.0;  ///< achieved, relative to the target
  int shot = -1;                                       ///< the shot being filmed (0-based), -1 between shots
  double ref_psi_deg = kNaN, ref_theta_deg = kNaN, ref_rho_m = kNaN;  ///< of the shot being filmed
};

struct TrialResult {
  std::vector<ShotOutcome> shots;         ///< in the assignment's order
  double min_separation_m = 0.0;          ///< smallest drone-drone distance (inf with one drone), m
  double min_obstacle_clearance_m = 0.0;  ///< smallest drone-obstacle distance, m
  std::vector<double> solve_ms;           ///< wall time of every MPC solve, ms
  std::vector<double> solve_cpu_ms;       ///< thread CPU time of every MPC solve, ms
  int budget_cuts = 0, failures = 0, solves = 0;
  double wall_s = 0.0;                           ///< wall time of the trial, s
  std::vector<std::vector<FlightSample>> trace;  ///< per drone (filled when asked)
  Trajectory target;                             ///< the lap the car drove
};

/// Flies trial `trial` of `plan` (which must hold an assignment). An error (ErrorCode::kInvalidInput,
/// or kNoPath for a reference path between shots) when the parameters are invalid or the plan has
/// no assignment; MPC failures are counted, not fatal (the drone hovers on the fallback inputs).
core::Result<TrialResult> FlyTrial(const VideographyScenario& s, const Plan& plan, const FlightParams& params,
                                   int trial, bool keep_trace);

}  // namespace swarmtrack::videography
