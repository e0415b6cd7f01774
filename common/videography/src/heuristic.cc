#include "swarmtrack/videography/heuristic.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

namespace swarmtrack::videography {

Vec3 RayCast(const Vec3& target, const Vec3& alpha, double rho_m, const std::vector<Ellipsoid>& obstacles,
             double* distance_m) {
  double d = rho_m;
  for (const Ellipsoid& o : obstacles) {
    if (const auto s = o.RayHit(target, alpha); s.has_value()) d = std::min(d, *s);
  }
  if (distance_m != nullptr) *distance_m = d;
  return target + d * alpha;
}

ShotPath ComputeShotPath(const Shot& shot, const Trajectory& target, const std::vector<Ellipsoid>& obstacles,
                         double q_dis) {
  ShotPath p;
  const std::size_t n = target.size();
  const std::vector<double> heading = target.Headings();
  p.xhat.resize(n);
  p.h_vid.resize(n);
  p.h_fine.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    double d = 0.0;
    p.xhat[k] = RayCast(target.Position(k), DesiredDirection(shot, heading[k]), shot.rho_m, obstacles, &d);
    p.h_vid[k] = shot.rho_m - d;
  }
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t a = k + 1 < n ? k : (k == 0 ? 0 : k - 1);
    const std::size_t b = std::min(n - 1, a + 1);
    const double rate2 = b > a ? ((p.xhat[b] - p.xhat[a]) / target.dt_s).squaredNorm() : 0.0;
    p.h_fine[k] = p.h_vid[k] + q_dis * rate2;
  }
  return p;
}

core::Result<ShotHeuristic> ComputeShotHeuristic(const Shot& shot, const std::vector<Trajectory>& samples,
                                                 const Trajectory& mean, const std::vector<Ellipsoid>& obstacles,
                                                 double q_dis) {
  auto result = ShotHeuristic();
  ShotHeuristic* out = &result;
  if (samples.empty() || mean.size() == 0) return MakeError(ErrorCode::kPlanFailed, "no sampled trajectories");
  const double dt = mean.dt_s;
  const std::size_t n = mean.size();
  out->duration_steps = static_cast<std::size_t>(std::lround(shot.tau_s / dt));
  out->first_step = static_cast<std::size_t>(std::ceil(shot.t0_s / dt - 1e-9));
  const double last_start = shot.tf_s - shot.tau_s;
  if (static_cast<double>(out->first_step) * dt > last_start + 1e-9 || out->first_step + out->duration_steps >= n) {
    std::ostringstream s;
    s << "window [" << shot.t0_s << ", " << shot.tf_s << "] s with tau " << shot.tau_s << " s holds no start on the "
      << dt << " s grid within the " << static_cast<double>(n - 1) * dt << " s trajectory";
    return MakeError(ErrorCode::kPlanFailed, s.str());
  }
  for (std::size_t k = out->first_step; static_cast<double>(k) * dt <= last_start + 1e-9 && k + out->duration_steps < n;
       ++k) {
    out->start_s.push_back(static_cast<double>(k) * dt);
  }
  out->paths.reserve(samples.size());
  for (const Trajectory& t : samples) out->paths.push_back(ComputeShotPath(shot, t, obstacles, q_dis));
  out->h_shot.assign(out->start_s.size(), 0.0);
  for (std::size_t i = 0; i < out->start_s.size(); ++i) {
    const std::size_t k0 = out->first_step + i;
    double sum = 0.0;
    for (const ShotPath& p : out->paths) {
      for (std::size_t k = k0; k <= k0 + out->duration_steps; ++k) sum += p.h_fine[k];
    }
    out->h_shot[i] = sum / static_cast<double>(out->paths.size() * (out->duration_steps + 1));
  }
  // x̃: the mean path with the mean direction of α over the samples.
  std::vector<std::vector<double>> headings;
  for (const Trajectory& t : samples) headings.push_back(t.Headings());
  out->reference.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    Vec3 alpha = Vec3::Zero();
    for (const auto& h : headings) alpha += DesiredDirection(shot, h[k]);
    out->reference[k] = RayCast(mean.Position(k), alpha.normalized(), shot.rho_m, obstacles);
  }
  return result;
}

std::vector<std::size_t> ImportanceSampleStarts(const std::vector<double>& h, std::size_t p, Rng& rng) {
  std::vector<std::size_t> all(h.size());
  std::iota(all.begin(), all.end(), std::size_t{0});
  if (p >= h.size()) return all;
  if (p == 0) return {};
  const double lo = *std::min_element(h.begin(), h.end());
  const double mean = std::accumulate(h.begin(), h.end(), 0.0) / static_cast<double>(h.size());
  double var = 0.0;
  for (double v : h) var += (v - mean) * (v - mean);
  const double temp = std::sqrt(var / static_cast<double>(h.size()));
  std::vector<double> w(h.size(), 1.0);
  if (temp > 1e-12) {
    for (std::size_t i = 0; i < h.size(); ++i) w[i] = std::exp(-(h[i] - lo) / temp);
  }
  std::vector<std::size_t> chosen;
  const std::size_t best = static_cast<std::size_t>(std::min_element(h.begin(), h.end()) - h.begin());
  chosen.push_back(best);
  w[best] = 0.0;
  while (chosen.size() < p) {
    const double total = std::accumulate(w.begin(), w.end(), 0.0);
    double u = rng.Uniform() * total;
    std::size_t pick = h.size();
    for (std::size_t i = 0; i < h.size(); ++i) {
      if (w[i] <= 0.0) continue;
      pick = i;  // the last positive weight absorbs rounding
      if ((u -= w[i]) < 0.0) break;
    }
    if (pick == h.size()) break;
    chosen.push_back(pick);
    w[pick] = 0.0;
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

double TransitionCost(const ShotHeuristic& from, std::size_t from_start_step, const ShotHeuristic& to,
                      std::size_t to_start_step, double dt_s, double v_max_mps, const TransitionWeights& w) {
  const std::size_t end_step = from_start_step + from.duration_steps;
  const double d_max = v_max_mps * (static_cast<double>(to_start_step) - static_cast<double>(end_step)) * dt_s;
  double sum = 0.0;
  const std::size_t n = std::min(from.paths.size(), to.paths.size());
  for (std::size_t s = 0; s < n; ++s) {
    const double d = (to.paths[s].xhat[to_start_step] - from.paths[s].xhat[end_step]).norm();
    const double excess = std::max(0.0, d - d_max);
    sum += std::sqrt(w.q_infeasible * excess * excess + w.q_distance * d * d);
  }
  return n == 0 ? 0.0 : sum / static_cast<double>(n);
}

}  // namespace swarmtrack::videography
