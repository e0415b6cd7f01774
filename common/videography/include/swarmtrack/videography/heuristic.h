#pragma once
/// The assignment heuristic (§III-A) and the transition cost (§III-B).
///
/// For a shot and one sampled target trajectory: α(t) from the shot's (θ, ψ) and the target's
/// heading, x*(t) = x_t + ρ α, and the ray cast x̂(t) = x_t + d α with d the smaller of ρ and the
/// first obstacle along α. H_vid = |x* - x̂| = ρ - d, H_dis = q_dis |dx̂/dt|^2 (forward difference),
/// H_fine = H_vid + H_dis, and H_shot(t) = the mean of H_fine over the steps in [t, t + τ]; all
/// expectations are sample means over the sampled trajectories. x̃(t) is the ray cast from the mean
/// path in the mean direction of α (the reference between shots).

#include <cstdint>
#include <vector>

#include "swarmtrack/core/random.h"
#include "swarmtrack/core/result.h"
#include "swarmtrack/videography/ellipsoid.h"
#include "swarmtrack/videography/error.h"
#include "swarmtrack/videography/shot.h"
#include "swarmtrack/videography/target_model.h"

namespace swarmtrack::videography {

/// Ray cast from `target` along unit `alpha`: the point at distance min(ρ, first obstacle hit).
/// `distance_m` (optional) receives that distance.
Vec3 RayCast(const Vec3& target, const Vec3& alpha, double rho_m, const std::vector<Ellipsoid>& obstacles,
             double* distance_m = nullptr);

/// x̂(t) of one shot along one trajectory, one point per step, and H_fine per step.
struct ShotPath {
  std::vector<Vec3> xhat;      ///< x̂ per step, m
  std::vector<double> h_vid;   ///< ρ - d per step, m
  std::vector<double> h_fine;  ///< H_vid + H_dis per step
};
ShotPath ComputeShotPath(const Shot& shot, const Trajectory& target, const std::vector<Ellipsoid>& obstacles,
                         double q_dis);

/// The heuristic of one shot over the sampled trajectories.
struct ShotHeuristic {
  std::size_t first_step = 0;      ///< step of the earliest start (ceil(t0 / dt))
  std::vector<double> start_s;     ///< every admissible start on the step grid, in [t0, tf - τ], s
  std::vector<double> h_shot;      ///< E[H_shot(t)] per admissible start
  std::size_t duration_steps = 0;  ///< round(τ / dt)
  std::vector<ShotPath> paths;     ///< per sampled trajectory
  std::vector<Vec3> reference;     ///< x̃ per step (mean path, mean α)
};
/// An error (ErrorCode::kPlanFailed) when the shot's window holds no start on the grid or runs past
/// the trajectories' end.
core::Result<ShotHeuristic> ComputeShotHeuristic(const Shot& shot, const std::vector<Trajectory>& samples,
                                                 const Trajectory& mean, const std::vector<Ellipsoid>& obstacles,
                                                 double q_dis);

/// Importance sampling of p start indices (into `h`), without replacement, with probability
/// ∝ exp(-(h - min h) / T), T the standard deviation of h over the window (uniform when h is
/// constant); the lowest-cost index is always included (the planner may then choose the heuristic's
/// best time, Fig. 4's circles). Returns sorted indices; all of them when p >= h.size().
std::vector<std::size_t> ImportanceSampleStarts(const std::vector<double>& h, std::size_t p, Rng& rng);

/// Q_t = diag(q_infeasible, q_distance) of H_trans.
struct TransitionWeights {
  double q_infeasible = 1e4;  ///< weight of max(0, d_trans - d_max)^2, 1/m^2
  double q_distance = 0.01;   ///< weight of d_trans^2, 1/m^2
};
/// H_trans(S_j^{ta}, S_k^{tb}) = E || [max(0, d_trans - d_max), d_trans] ||_{Q_t}, d_trans =
/// |x̂_k(t_b) - x̂_j(t_a + τ_j)| per sample, d_max = v_max (t_b - t_a - τ_j) (>= 0 required).
double TransitionCost(const ShotHeuristic& from, std::size_t from_start_step, const ShotHeuristic& to,
                      std::size_t to_start_step, double dt_s, double v_max_mps, const TransitionWeights& w);

}  // namespace swarmtrack::videography
