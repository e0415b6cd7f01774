#include "swarmtrack/videography/planner.h"

#include <chrono>
#include <cmath>
#include <sstream>

#include "swarmtrack/core/clock.h"

namespace swarmtrack::videography {

namespace {
constexpr std::uint64_t kSampleTag = 0x7669647361ULL;    // "vidsa"
constexpr std::uint64_t kImportanceTag = 0x76696469ULL;  // "vidi"
}  // namespace

bool VideographyScenario::IsValid(std::string* why) const {
  auto fail = [&](const std::string& text) {
    if (why != nullptr) *why = text;
    return false;
  };
  std::string w;
  if (drones < 1 || drones > 100) return fail("drones: must be in [1, 100] (got " + std::to_string(drones) + ")");
  if (!target.IsValid(&w)) return fail("target." + w);
  if (!mpc.IsValid(&w)) return fail("mpc." + w);
  const PlannerParams& p = planner;
  if (p.warmup_laps < 2 || p.warmup_laps > 1000) return fail("planner.warmup_laps: must be in [2, 1000]");
  if (p.trajectory_samples < 1 || p.trajectory_samples > 10000)
    return fail("planner.trajectory_samples: must be in [1, 10000]");
  if (!(p.reg_std_m >= 0 && p.reg_std_m <= 10)) return fail("planner.reg_std_m: must be in [0, 10]");
  if (p.samples_per_shot < 1 || p.samples_per_shot > 1000)
    return fail("planner.samples_per_shot: must be in [1, 1000]");
  if (!(p.q_dis >= 0 && p.q_dis <= 1e6)) return fail("planner.q_dis: must be in [0, 1e6]");
  if (!(p.transition.q_infeasible >= 0 && p.transition.q_infeasible <= 1e12))
    return fail("planner.q_infeasible: must be in [0, 1e12]");
  if (!(p.transition.q_distance >= 0 && p.transition.q_distance <= 1e12))
    return fail("planner.q_distance: must be in [0, 1e12]");
  if (!(p.drone_speed_mps > 0 && p.drone_speed_mps <= 100)) return fail("planner.drone_speed_mps: must be in (0, 100]");
  if (!(p.time_limit_s > 0 && p.time_limit_s <= 1e5)) return fail("planner.time_limit_s: must be in (0, 1e5]");
  if (!(p.path_clearance_m >= 0 && p.path_clearance_m <= 100))
    return fail("planner.path_clearance_m: must be in [0, 100]");
  if (p.roadmap_milestones < 10 || p.roadmap_milestones > 100000)
    return fail("planner.roadmap_milestones: must be in [10, 100000] (got " + std::to_string(p.roadmap_milestones) +
                ")");
  if (shots.empty()) return fail("shots: at least one shot is needed");
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    if (!obstacles[i].IsValid(&w)) return fail("obstacles[" + std::to_string(i) + "]." + w);
  }
  for (std::size_t i = 0; i < shots.size(); ++i) {
    if (!shots[i].IsValid(&w)) return fail("shots[" + std::to_string(i) + "]." + w);
    if (shots[i].tf_s > target.lap_s + 1e-9) {
      std::ostringstream s;
      s << "shots[" << i << "].tf_s: must be within the lap, <= target.lap_s = " << target.lap_s << " (got "
        << shots[i].tf_s << ")";
      return fail(s.str());
    }
  }
  const int n = 720;
  for (int k = 0; k < n; ++k) {
    const Vec2 xy = LapPoint(target, static_cast<double>(k) / n);
    const Vec3 p3(xy.x(), xy.y(), target.height_m);
    for (std::size_t i = 0; i < obstacles.size(); ++i) {
      if (obstacles[i].Contains(p3, planner.path_clearance_m)) {
        std::ostringstream s;
        s << "obstacles[" << i
          << "]: the target's nominal path passes within planner.path_clearance_m = " << planner.path_clearance_m
          << " m of it (at x = " << xy.x() << ", y = " << xy.y() << ")";
        return fail(s.str());
      }
    }
  }
  return true;
}

core::Result<Plan> BuildProblem(const VideographyScenario& s) {
  const core::Stopwatch t0;
  std::string why;
  if (!s.IsValid(&why)) return MakeError(ErrorCode::kInvalidScenario, why);
  auto result = Plan();
  Plan* plan = &result;
  const PlannerParams& p = s.planner;
  for (int lap = 0; lap < p.warmup_laps; ++lap)
    plan->warmup.push_back(DriveLap(s.target, s.seed, static_cast<std::uint64_t>(lap)));
  const TrajectoryDistribution dist = TrajectoryDistribution::Fit(plan->warmup, p.reg_std_m);
  plan->mean = dist.Mean();
  Rng rng(DeriveSeed(s.seed, {kSampleTag}));
  for (int k = 0; k < p.trajectory_samples; ++k) plan->samples.push_back(dist.Sample(rng));

  auto heuristics = std::make_shared<std::vector<ShotHeuristic>>(s.shots.size());
  plan->sampled.resize(s.shots.size());
  AssignmentProblem& problem = plan->problem;
  problem.drones = s.drones;
  for (std::size_t j = 0; j < s.shots.size(); ++j) {
    auto computed = ComputeShotHeuristic(s.shots[j], plan->samples, plan->mean, s.obstacles, p.q_dis);
    if (!computed) {
      return MakeError(ErrorCode::kPlanFailed, "shots[" + std::to_string(j) + "]: " + computed.error().message);
    }
    (*heuristics)[j] = std::move(computed).value();
    Rng irng(DeriveSeed(s.seed, {kImportanceTag, j}));
    const ShotHeuristic& h = (*heuristics)[j];
    plan->sampled[j] = ImportanceSampleStarts(h.h_shot, static_cast<std::size_t>(p.samples_per_shot), irng);
    problem.tau_s.push_back(static_cast<double>(h.duration_steps) * s.target.dt_s);
    std::vector<Candidate> c;
    for (std::size_t i : plan->sampled[j]) c.push_back({h.start_s[i], h.h_shot[i]});
    problem.candidates.push_back(c);
  }
  plan->heuristics = *heuristics;
  const auto sampled = std::make_shared<std::vector<std::vector<std::size_t>>>(plan->sampled);
  const double dt = s.target.dt_s, vmax = p.drone_speed_mps;
  const TransitionWeights w = p.transition;
  problem.transition = [heuristics, sampled, dt, vmax, w](std::size_t j, std::size_t a, std::size_t k, std::size_t b) {
    const ShotHeuristic &hj = (*heuristics)[j], &hk = (*heuristics)[k];
    return TransitionCost(hj, hj.first_step + (*sampled)[j][a], hk, hk.first_step + (*sampled)[k][b], dt, vmax, w);
  };
  plan->heuristic_time_s = t0.ElapsedSeconds();
  return result;
}

core::Result<Plan> PlanShots(const VideographyScenario& s, const IlpOptions& options) {
  auto plan = BuildProblem(s);
  if (!plan) return plan;
  plan->result = SolveIlp(plan->problem, options);
  if (plan->result.status == AssignmentStatus::kInvalidInput) {
    return MakeError(ErrorCode::kPlanFailed, plan->result.diagnosis);
  }
  return plan;
}

}  // namespace swarmtrack::videography
