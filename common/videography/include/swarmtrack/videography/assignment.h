#pragma once
/// Shot assignment as PDAG-Minimum-Paths (§III-C) solved by the ILP (6) on CBC (§III-D), plus an
/// exhaustive solver (the tests' reference) and a greedy baseline (the benchmark's).
///
/// Vertices: one per (shot, sampled start) with its H_shot, and one per drone. Edges: drone -> every
/// shot vertex (cost H_shot, eq. 5) and (j, t_a) -> (k, t_b) for k != j with t_b >= t_a + τ_j (3e)
/// (cost H_shot + H_trans, eq. 4). One binary per edge (6b); (6c) exactly one edge into each shot;
/// (6d) out <= in at every shot vertex; (6e) at most one edge out of each drone. Drones are
/// interchangeable, so we add n_d - 1 symmetry rows (drone d is used only if drone d - 1 is), which
/// keep the optimum and spare CBC from exploring permuted copies (IlpOptions::symmetry_rows).

#include <functional>
#include <string>
#include <vector>

namespace swarmtrack::videography {

/// A sampled start of one shot: a vertex of the PDAG.
struct Candidate {
  double start_s = 0.0;  ///< start time t, s
  double cost = 0.0;     ///< H_shot(t), >= 0
};

struct AssignmentProblem {
  int drones = 2;                                  ///< n_d, >= 1
  std::vector<double> tau_s;                       ///< per shot, s, > 0
  std::vector<std::vector<Candidate>> candidates;  ///< per shot: its sampled starts (3d)
  /// H_trans from (shot j, candidate a) to (shot k, candidate b); only called for time-ordered pairs.
  std::function<double(std::size_t j, std::size_t a, std::size_t k, std::size_t b)> transition;

  std::size_t shots() const { return tau_s.size(); }
  /// False with the offending field named (sizes, non-finite or negative costs, drones < 1).
  bool IsValid(std::string* why) const;
};

enum class AssignmentStatus {
  kOptimal,              ///< proven optimal
  kInfeasible,           ///< no assignment exists; `diagnosis` names the constraint family
  kTimeLimit,            ///< stopped by the time limit with a feasible assignment (gap in best_bound)
  kTimeLimitNoSolution,  ///< stopped by the time limit before any assignment was found
  kInvalidInput,         ///< the problem failed IsValid; `diagnosis` says why
};
const char* ToString(AssignmentStatus s);

struct AssignedShot {
  int drone = 0;              ///< 0-based
  std::size_t shot = 0;       ///< 0-based shot index
  std::size_t candidate = 0;  ///< index into candidates[shot]
  double start_s = 0.0, end_s = 0.0;
  double shot_cost = 0.0;        ///< H_shot
  double transition_cost = 0.0;  ///< H_trans from the drone's previous shot (0 for its first)
};

struct AssignmentResult {
  AssignmentStatus status = AssignmentStatus::kInvalidInput;
  double objective = 0.0;                ///< (3a) of `assignment`
  double best_bound = 0.0;               ///< lower bound on (3a) (= objective when optimal)
  std::vector<AssignedShot> assignment;  ///< sorted by drone, then start
  int variables = 0, constraints = 0;    ///< size of the ILP (0 for the other solvers)
  double solve_time_s = 0.0;
  std::string diagnosis;  ///< why it is infeasible / invalid
};

struct IlpOptions {
  double time_limit_s = 60.0;
  bool symmetry_rows = true;
  std::string lp_path;  ///< when not empty, the instance is also written there as an LP file
};

/// The ILP (6) on CBC.
AssignmentResult SolveIlp(const AssignmentProblem& p, const IlpOptions& options = {});
/// Every choice of start per shot and drone per shot (p^|S| n_d^|S| of them): tests only.
AssignmentResult SolveExhaustive(const AssignmentProblem& p);
/// Baseline: shots in order of their cheapest start; each takes the (drone, start) that adds the
/// least cost among those that keep the drone's shots time-ordered. May fail where the ILP does not.
AssignmentResult SolveGreedy(const AssignmentProblem& p);

/// Names the constraint family an infeasible instance cannot meet, e.g. "(6c) with (6e): shots 3
/// and 4 overlap (no sampled starts let one follow the other) and only 1 drone is free". Shots are
/// numbered from 1 in messages.
std::string DiagnoseInfeasible(const AssignmentProblem& p);

/// True when `a` is a valid assignment of `p`: each shot once, a sampled start, per drone
/// time-ordered with (3e), drones in range; `why` names the first violation.
bool CheckAssignment(const AssignmentProblem& p, const std::vector<AssignedShot>& a, std::string* why);

/// (3a) of an assignment (recomputed from `p`, not from the stored costs).
double AssignmentCost(const AssignmentProblem& p, const std::vector<AssignedShot>& a);

}  // namespace swarmtrack::videography
