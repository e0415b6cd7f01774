#include "videography_report.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>

namespace swarmtrack::cli {
namespace {
namespace vg = videography;

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::round(q * static_cast<double>(v.size() - 1)))];
}
struct MeanStd {
  double mean = 0.0, std = 0.0;
};
MeanStd Stats(const std::vector<double>& v) {
  MeanStd m;
  if (v.empty()) return m;
  for (double x : v) m.mean += x;
  m.mean /= static_cast<double>(v.size());
  if (v.size() > 1) {
    for (double x : v) m.std += (x - m.mean) * (x - m.mean);
    m.std = std::sqrt(m.std / static_cast<double>(v.size() - 1));
  }
  return m;
}
}  // namespace

nlohmann::json VideographyReport(const vg::VideographyScenario& sc, const std::string& scenario_path,
                                 const std::string& plan_line, const std::vector<vg::TrialResult>& results,
                                 double flown_s, std::ostream& os) {
  const int runs = static_cast<int>(results.size());
  std::vector<double> solve_ms, solve_cpu_ms;
  int cuts = 0, failures = 0, solves = 0;
  double min_sep = std::numeric_limits<double>::infinity(), min_clear = std::numeric_limits<double>::infinity();
  double wall = 0.0;
  for (const vg::TrialResult& r : results) {
    solve_ms.insert(solve_ms.end(), r.solve_ms.begin(), r.solve_ms.end());
    solve_cpu_ms.insert(solve_cpu_ms.end(), r.solve_cpu_ms.begin(), r.solve_cpu_ms.end());
    cuts += r.budget_cuts;
    failures += r.failures;
    solves += r.solves;
    min_sep = std::min(min_sep, r.min_separation_m);
    min_clear = std::min(min_clear, r.min_obstacle_clearance_m);
    wall += r.wall_s;
  }
  const double speed = static_cast<double>(runs) * flown_s / std::max(1e-9, wall);
  os << "scenario            " << sc.name << " (" << sc.drones << " drones, " << sc.shots.size() << " shots, " << runs
     << " runs of " << sc.target.lap_s << " s)\n"
     << "plan                " << plan_line << "\n\n"
     << " shot drone start_s   psi err (deg)   theta err (deg)   rho err (m)      occluded\n";
  nlohmann::json j;
  j["scenario"] = sc.name;
  j["source"] = scenario_path;
  j["mode"] = "simulate";
  j["runs"] = runs;
  j["seed"] = sc.seed;
  j["drones"] = sc.drones;
  j["shots"] = nlohmann::json::array();
  os << std::fixed;
  for (std::size_t i = 0; i < results.front().shots.size(); ++i) {
    std::vector<double> psi, theta, rho, occ;
    for (const vg::TrialResult& r : results) {
      psi.push_back(r.shots[i].psi_error_deg);
      theta.push_back(r.shots[i].theta_error_deg);
      rho.push_back(r.shots[i].rho_error_m);
      occ.push_back(r.shots[i].occluded_fraction);
    }
    const vg::ShotOutcome& o = results.front().shots[i];
    const MeanStd a = Stats(psi), b = Stats(theta), c = Stats(rho), d = Stats(occ);
    os << std::setw(5) << o.shot + 1 << std::setw(6) << o.drone + 1 << std::setw(8) << std::setprecision(1) << o.start_s
       << std::setw(9) << std::setprecision(2) << a.mean << " ± " << std::setw(5) << a.std << std::setw(11) << b.mean
       << " ± " << std::setw(5) << b.std << std::setw(9) << c.mean << " ± " << std::setw(5) << c.std << std::setw(9)
       << d.mean << "\n";
    j["shots"].push_back({{"shot", o.shot + 1},
                          {"drone", o.drone + 1},
                          {"start_s", o.start_s},
                          {"psi_error_deg", a.mean},
                          {"psi_error_deg_std", a.std},
                          {"theta_error_deg", b.mean},
                          {"theta_error_deg_std", b.std},
                          {"rho_error_m", c.mean},
                          {"rho_error_m_std", c.std},
                          {"occluded_fraction", d.mean}});
  }
  const auto finite_or_null = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  j["min_separation_m"] = finite_or_null(min_sep);
  j["min_obstacle_clearance_m"] = finite_or_null(min_clear);
  j["mpc_solve_ms_median"] = Quantile(solve_ms, 0.5);
  j["mpc_solve_ms_max"] = Quantile(solve_ms, 1.0);
  j["mpc_solve_cpu_ms_median"] = Quantile(solve_cpu_ms, 0.5);
  j["mpc_budget_cuts"] = cuts;
  j["mpc_budget"] = std::to_string(sc.mpc.max_iterations) + " iterations";
  j["mpc_solves"] = solves;
  j["mpc_failures"] = failures;
  j["speed_x_realtime"] = speed;
  os << std::setprecision(2) << "\nmin separation      " << min_sep << " m (safety radius " << sc.mpc.safety_radius_m
     << " m)\n"
     << "min clearance       " << min_clear << " m to the obstacles (margin " << sc.mpc.obstacle_margin_m << " m)\n"
     << "MPC solve           median " << Quantile(solve_ms, 0.5) << " ms, max " << Quantile(solve_ms, 1.0)
     << " ms wall (CPU median " << Quantile(solve_cpu_ms, 0.5) << " ms); budget " << sc.mpc.max_iterations
     << " iterations cut " << cuts << " of " << solves << " solves; " << failures << " failed\n"
     << "speed               " << speed << "x real time\n";
  return j;
}

}  // namespace swarmtrack::cli
