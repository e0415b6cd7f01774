#pragma once
/// The high-level shot planner, Algorithm 1: warm-up laps -> trajectory distribution -> per shot
/// H_shot and importance-sampled starts -> H_trans -> ILP (6). Pure; the scenario file loader is in
/// videography/scenario.h (swarmtrack::videography_scenario).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "swarmtrack/core/result.h"
#include "swarmtrack/videography/assignment.h"
#include "swarmtrack/videography/ellipsoid.h"
#include "swarmtrack/videography/error.h"
#include "swarmtrack/videography/heuristic.h"
#include "swarmtrack/videography/mpc.h"
#include "swarmtrack/videography/shot.h"
#include "swarmtrack/videography/target_model.h"

namespace swarmtrack::videography {

struct PlannerParams {
  int warmup_laps = 10;           ///< laps driven to fit the distribution (§V: ten), in [2, 1000]
  int trajectory_samples = 20;    ///< trajectories drawn from it for the expectations, in [1, 10000]
  double reg_std_m = 0.05;        ///< Gaussian regularisation (TrajectoryDistribution::Fit), m
  int samples_per_shot = 20;      ///< p (§V: twenty), in [1, 1000]
  double q_dis = 0.05;            ///< weight of H_dis, s^2/m
  TransitionWeights transition;   ///< Q_t
  double drone_speed_mps = 2.0;   ///< speed limit for d_max, m/s
  double time_limit_s = 60.0;     ///< ILP time limit, s
  double path_clearance_m = 0.3;  ///< the target's nominal path must clear every obstacle by this, m
  /// Milestones of the PRM* roadmap the reference paths between shots are found on (roadmap.h), in
  /// [10, 100000]; its clearance is mpc.obstacle_margin_m.
  int roadmap_milestones = 300;
};

/// One videography set-up: the target's laps, the obstacles, the shots and the team.
struct VideographyScenario {
  std::string name = "unnamed";
  std::string description;
  std::uint64_t seed = 1;
  int drones = 2;
  LapModelParams target;
  PlannerParams planner;
  MpcParams mpc;  ///< the viewpoint MPC of every drone (flight.h), [mpc] in the file
  std::vector<Ellipsoid> obstacles;
  std::vector<Shot> shots;

  /// Every part's own checks plus consistency (shot windows inside the lap, the path clear of the
  /// obstacles); `why` names the field, e.g. "shots[3].tau_s: ..." or "obstacles[1]: ...".
  bool IsValid(std::string* why) const;
};

struct Plan {
  std::vector<Trajectory> warmup;                 ///< the warm-up laps
  Trajectory mean;                                ///< E[x_t(t)]
  std::vector<Trajectory> samples;                ///< drawn from the fitted Gaussian
  std::vector<ShotHeuristic> heuristics;          ///< per shot
  std::vector<std::vector<std::size_t>> sampled;  ///< per shot: indices into heuristics[j].start_s
  AssignmentProblem problem;                      ///< the PDAG instance (its transition owns what it needs)
  AssignmentResult result;                        ///< ILP (6)
  double heuristic_time_s = 0.0;                  ///< laps, distribution, H_shot, sampling (not H_trans), s
};

/// Runs Algorithm 1: the plan, or an error when the scenario is invalid (kInvalidScenario) or a shot
/// window does not fit the trajectory (kPlanFailed); an infeasible ILP is not a failure (see
/// Plan::result.status).
core::Result<Plan> PlanShots(const VideographyScenario& s, const IlpOptions& options);

/// Builds only the PDAG instance (everything but the ILP): the benchmark times solvers on it.
core::Result<Plan> BuildProblem(const VideographyScenario& s);

}  // namespace swarmtrack::videography
