#pragma once
/// Optimal positioning of one multi-camera agent over n targets (§4) and the metrics of §5.
///
/// Index terms for target i at vehicle position p = ^wp_b (all lengths in metres, f_i too):
///   d_i        = ||p - t_i||                              Euclidean range (eq. 13)
///   tan^2 g_i  = ((x - x_i)^2 + (y - y_i)^2) / (z - z_i)^2   verticality (eq. 6)
///   J_i        = eps_i [ eps_d/2 (d_i - h_min)^2 / (f_i - r_lim h_min)^2 + eps_g/2 tan^2 g_i ]
/// with eps_d = r_lim^2, eps_g = 1 / tan^2 gamma_lim (eqs. 12, 15, 16). OptUniform minimises
/// sum_i J_i (eq. 18), OptMinMax minimises max_i J_i (eq. 21-22), both for h_min <= z <= h_max.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "swarmtrack/chameleon/status.h"
#include "swarmtrack/core/types.h"

namespace swarmtrack::chameleon {

/// Targets, cameras and index parameters. Camera i (focal_m[i]) tracks target i.
struct PositioningProblem {
  std::vector<Vec3> targets;      ///< ^wp_{t_i} [m]; each z_i must be < h_min
  std::vector<double> focal_m;    ///< f_i [m] (50 mm = 0.05), one per target
  /// eps_i > 0, one per target, or empty for eps_i = 1 (the unweighted eq. 16). Used as given:
  /// the paper normalises sum eps_i = 1, which scales the index but does not move the optimum.
  std::vector<double> weights;
  double h_min = 10.0;            ///< lowest admissible vehicle altitude z [m], > 0
  double h_max = 100.0;           ///< highest admissible altitude [m], > h_min
  double gamma_lim_rad = DegToRad(70.0);  ///< verticality giving J_gamma = 1, in (0, pi/2)
  /// Admissible minimum projection ratio r_lim (dimensionless). NaN = paper default
  /// r_max / 30 with r_max = f / h_min (eq. 14), f = the longest focal length, which gives
  /// 1.667e-4 for f = 50 mm and h_min = 10 m (§5 quotes 1.66e-4).
  double r_lim = kNaN;

  /// Names the first offending field in *why: NaN/inf values, h_min <= 0 or h_min >= h_max,
  /// a target at or above h_min, coincident targets (closer than 1e-6 m), focal_m/weights
  /// counts that differ from the number of targets, f_i <= r_lim h_min, gamma_lim range.
  bool IsValid(std::string* why) const;

  double RLim() const;                         ///< r_lim with the default applied
  double EpsD() const;                         ///< eps_d = r_lim^2
  double EpsGamma() const;                     ///< eps_g = 1 / tan^2 gamma_lim
  double Weight(std::size_t i) const;          ///< eps_i
  /// c_i = eps_i eps_d / (f_i - r_lim h_min)^2 [1/m^2]
  double DistanceCoefficient(std::size_t i) const;
  std::size_t size() const { return targets.size(); }
};

/// Per-target quantities at one vehicle position.
struct TargetMetrics {
  double distance_m = 0.0;      ///< d_i
  double optical_range = 0.0;   ///< d_i / f_i (dimensionless; inverse projection ratio)
  double verticality_rad = 0.0; ///< gamma_{t_i}, deficit of verticality (0 = zenithal)
  double j = 0.0;               ///< J_i (weighted)
};

/// Instantaneous mean and max over targets of the three §5 measures.
struct MetricsSummary {
  double mean_optical_range = 0.0, max_optical_range = 0.0;
  double mean_verticality_rad = 0.0, max_verticality_rad = 0.0;
  double mean_j = 0.0, max_j = 0.0;
};

std::vector<TargetMetrics> EvaluateTargets(const PositioningProblem& problem, const Vec3& p);
MetricsSummary Summarise(const std::vector<TargetMetrics>& per_target);

/// J_i at p (weighted); +inf when p is not strictly above target i.
double TargetIndex(const PositioningProblem& problem, std::size_t i, const Vec3& p);
/// Uniform index sum_i J_i (eq. 16).
double UniformIndex(const PositioningProblem& problem, const Vec3& p);
/// Min-max index max_i J_i (eq. 22).
double MinMaxIndex(const PositioningProblem& problem, const Vec3& p);
/// Approximate index sum_i J'_i with J'_d = eps_d (d^2 - h_min^2) / (2 (f - r_lim h_min)^2) (eq. 19-20).
double ApproximateIndex(const PositioningProblem& problem, const Vec3& p);

enum class Strategy {
  kNaiveUniform,     ///< centroid of the targets at h_mean = (h_min + h_max) / 2
  kNaiveConvexHull,  ///< area centroid of the hull polygon of the targets at h_mean
  kAnalytic,         ///< closed-form optimum of the approximate index (App. B), h clamped
  kOptUniform,       ///< eq. (18) on Ceres, bounded nonlinear least squares
  kOptMinMax,        ///< eq. (21) as epigraph NLP on NLopt SLSQP
};

std::string_view StrategyName(Strategy s);  ///< "naive-uniform", "naive-hull", ...
/// Parses the names of StrategyName; false for anything else.
bool ParseStrategy(std::string_view name, Strategy* s);

struct SolveOptions {
  /// Start for the iterative strategies. Empty = analytic solution (OptUniform, as in §4.2.3)
  /// or hull centre at the analytic altitude (OptMinMax, as suggested in §4.2.4).
  std::optional<Vec3> initial_guess;
  int max_iterations = 100;
  /// Convergence tolerance (relative, on the index and the parameters).
  double tolerance = 1e-12;
};

struct PositioningResult {
  ErrorCode status = ErrorCode::kOk;
  Vec3 position = Vec3::Constant(kNaN);  ///< ^wp_b* [m]
  /// The index the strategy stands for: max_i J_i for OptMinMax, sum_i J_i otherwise.
  double index = kNaN;
  int iterations = 0;  ///< solver iterations (0 for closed forms)
  std::string message; ///< why, when status != kOk
};

/// Runs one strategy. Never throws: invalid problems give kInvalidInput with the reason in
/// message; solver failures give kNumericalFailure (position then holds the start point).
PositioningResult SolvePositioning(const PositioningProblem& problem, Strategy strategy,
                                   const SolveOptions& options = {});

/// Centroid of the targets' ground projections (z = 0).
Vec2 TargetCentroid(const std::vector<Vec3>& targets);
/// Convex hull of the ground projections, counter-clockwise, no collinear points.
std::vector<Vec2> ConvexHull(std::vector<Vec2> points);
/// Area centroid of the hull polygon ("centre of the convex hull", §4.1). Degenerate hulls:
/// one point -> that point; collinear points -> midpoint of the extreme points.
Vec2 HullCentroid(const std::vector<Vec3>& targets);

/// Closed-form minimiser of the approximate index (App. B) for general f_i and eps_i, before
/// clamping. u = 1/h^2 solves the quartic
///   p2 u^4 + p1 u^3 + (p0 - C a1^2) u^2 - 2 C a0 a1 u - C a0^2 = 0
/// (C = a0 = sum c_i, a1 = sum eps_i eps_g, p_k from the weighted target moments), then
/// x, y = sum (c_i + eps_i eps_g u) (x_i, y_i) / sum (c_i + eps_i eps_g u). Altitudes are
/// measured from the mean target height. Returns kNumericalFailure if no positive root exists
/// (all targets on one vertical, where the unconstrained optimum is h -> 0).
core::Status AnalyticUnconstrained(const PositioningProblem& problem, Vec3* p);
/// x, y minimising the approximate index at a fixed altitude z (the weighted average above).
Vec2 AnalyticGroundPoint(const PositioningProblem& problem, double z);

/// Dense brute-force reference for tests and benchmarks: a 3-D grid over the target bounding
/// box x [h_min, h_max], repeatedly re-centred on the best node and halved. Both indices are
/// convex, so the zoom keeps the basin; a randomly rotated stencil search (fixed seed) then
/// walks along min-max ridges that a grid straddles. Accurate to ~1e-9 relative in the index.
Vec3 BruteForceMinimum(const PositioningProblem& problem, bool minmax, int grid = 21,
                       int levels = 60);

}  // namespace swarmtrack::chameleon
