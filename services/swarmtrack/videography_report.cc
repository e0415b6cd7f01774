#include "videography_report.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>

#include "swarmtrack/report/plots.h"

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
const char* kTerminal = "set terminal pngcairo size 1200,900 enhanced font 'sans,10'\n";
}  // namespace

// Fig. 5: per drone, ψ, θ, ρ against time (mean ± std over the runs), the reference during each
// shot, shot windows shaded.
core::Status WriteVideographyFig5(const std::string& dir, const vg::VideographyScenario& s,
                                  const std::vector<vg::TrialResult>& runs, std::vector<std::string>* pngs) {
  for (int d = 0; d < s.drones; ++d) {
    const auto di = static_cast<std::size_t>(d);
    const std::string base = "fig5_drone" + std::to_string(d + 1);
    std::ofstream f(dir + "/" + base + ".dat");
    f << "# t psi_mean psi_std theta_mean theta_std rho_mean rho_std ref_psi ref_theta ref_rho in_shot\n";
    const std::vector<videography::FlightSample>& r0 = runs.front().trace[di];
    for (std::size_t k = 0; k < r0.size(); ++k) {
      std::vector<double> psi, theta, rho;
      const double anchor = std::isnan(r0[k].ref_psi_deg) ? r0[k].psi_deg : r0[k].ref_psi_deg;
      for (const videography::TrialResult& r : runs) {
        const videography::FlightSample& q = r.trace[di][k];
        psi.push_back(anchor + RadToDeg(WrapPi(DegToRad(q.psi_deg - anchor))));  // unwrapped near the anchor
        theta.push_back(q.theta_deg);
        rho.push_back(q.rho_m);
      }
      const MeanStd a = Stats(psi), b = Stats(theta), c = Stats(rho);
      f << r0[k].t_s << " " << a.mean << " " << a.std << " " << b.mean << " " << b.std << " " << c.mean << " " << c.std
        << " " << r0[k].ref_psi_deg << " " << r0[k].ref_theta_deg << " " << r0[k].ref_rho_m << " "
        << (r0[k].shot >= 0 ? 1 : 0) << "\n";
    }
    f.close();
    if (!f) return report::MakeError(report::ErrorCode::kCannotWrite, "cannot write " + dir + "/" + base + ".dat");
    std::ofstream g(dir + "/" + base + ".gp");
    g << kTerminal << "set output '" << base << ".png'\nset datafile missing 'nan'\n"
      << "set multiplot layout 3,1 title 'Fig. 5: drone " << d + 1 << " viewpoint (mean ± std over " << runs.size()
      << " runs), reference in shots (orange), shots shaded'\nset grid\nset xrange [0:" << s.target.lap_s << "]\n"
      << "set style fill transparent solid 0.25 noborder\n";
    // Shot windows of this drone (from run 1's trace: the same schedule in every run), shaded.
    int objects = 0;
    for (std::size_t k = 0; k < r0.size(); ++k) {
      if (r0[k].shot < 0 || (k > 0 && r0[k - 1].shot == r0[k].shot)) continue;
      std::size_t e = k;
      while (e + 1 < r0.size() && r0[e + 1].shot == r0[k].shot) ++e;
      g << "set object " << ++objects << " rect from " << r0[k].t_s << ", graph 0 to " << r0[e].t_s
        << ", graph 1 fc rgb '#a0e0a0' fs solid 0.4 noborder behind\n";
    }
    const char* names[3] = {"psi (deg)", "theta (deg)", "rho (m)"};
    for (int p = 0; p < 3; ++p) {
      const int m = 2 + 2 * p, sd = 3 + 2 * p, ref = 8 + p;
      g << "set ylabel '" << names[p] << "'\n"
        << (p == 2 ? "set xlabel 't (s)'\n" : "unset xlabel\n") << "plot '" << base << ".dat' using 1:($" << m << "-$"
        << sd << "):($" << m << "+$" << sd << ") with filledcurves lc rgb '#4060ff' notitle, '' using 1:" << m
        << " with lines lw 2 lc rgb '#2040c0' title 'achieved', '' using 1:" << ref
        << " with lines lw 4 lc rgb '#ff8000' title 'reference'\n";
    }
    g << "unset multiplot\n";
    g.close();
    if (core::Status drawn = report::RunGnuplot(dir + "/" + base + ".gp"); !drawn.ok()) return drawn;
    pngs->push_back(dir + "/" + base + ".png");
  }
  return core::Status::Ok();
}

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
