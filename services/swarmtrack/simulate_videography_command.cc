// swarmtrack simulate VIDEOGRAPHY_SCENARIO [--runs N] [--seed S] [--set key=value]... [--json FILE] [--plot DIR]
// The videography flight of Ray et al. (IROS 2021) in one process: plan-shots' assignment, then every
// drone's viewpoint MPC in closed loop, the car driving a fresh lap per run (§V's ten trials).

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "swarmtrack/report/plots.h"
#include "swarmtrack/report/progress.h"
#include "swarmtrack/report/report.h"
#include "swarmtrack/videography/flight.h"
#include "swarmtrack/videography/flight_steps.h"
#include "swarmtrack/videography/scenario.h"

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

// Fig. 5: per drone, ψ, θ, ρ against time (mean ± std over the runs), the reference during each
// shot, shot windows shaded.
bool WriteFig5(const std::string& dir, const vg::VideographyScenario& s, const std::vector<vg::TrialResult>& runs,
               std::vector<std::string>* pngs, std::string* why) {
  for (int d = 0; d < s.drones; ++d) {
    const auto di = static_cast<std::size_t>(d);
    const std::string base = "fig5_drone" + std::to_string(d + 1);
    std::ofstream f(dir + "/" + base + ".dat");
    f << "# t psi_mean psi_std theta_mean theta_std rho_mean rho_std ref_psi ref_theta ref_rho in_shot\n";
    const std::vector<vg::FlightSample>& r0 = runs.front().trace[di];
    for (std::size_t k = 0; k < r0.size(); ++k) {
      std::vector<double> psi, theta, rho;
      const double anchor = std::isnan(r0[k].ref_psi_deg) ? r0[k].psi_deg : r0[k].ref_psi_deg;
      for (const vg::TrialResult& r : runs) {
        const vg::FlightSample& q = r.trace[di][k];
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
    if (!f) {
      *why = "cannot write " + dir + "/" + base + ".dat";
      return false;
    }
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
    if (!report::RunGnuplot(dir + "/" + base + ".gp", why)) return false;
    pngs->push_back(dir + "/" + base + ".png");
  }
  return true;
}

// Fig. 6 with the flown paths of run 0: obstacles, the car's lap, each drone's path, dots in shots.
bool WriteFig6Flown(const std::string& dir, const vg::VideographyScenario& s, const vg::Plan& plan,
                    const vg::TrialResult& run, std::vector<std::string>* pngs, std::string* why) {
  std::ofstream d(dir + "/fig6_flown.dat");
  for (const vg::Ellipsoid& o : s.obstacles) {
    for (int k = 0; k <= 72; ++k) {
      const double a = 2 * kPi * k / 72;
      const Vec3 p = o.centre + o.rotation * Vec3(o.semi_axes.x() * std::cos(a), o.semi_axes.y() * std::sin(a), 0);
      d << p.x() << " " << p.y() << "\n";
    }
    d << "\n";
  }
  d << "\n\n";
  for (std::size_t k = 0; k < plan.mean.size(); ++k)
    d << plan.mean.xy[k].x() << " " << plan.mean.xy[k].y() << " " << plan.mean.Speed(k) << "\n";
  d << "\n\n";
  for (const Vec2& p : run.target.xy) d << p.x() << " " << p.y() << "\n";
  d << "\n\n";
  for (const auto& trace : run.trace) {
    for (const vg::FlightSample& q : trace)
      d << q.position.x() << " " << q.position.y() << " " << (q.shot >= 0 ? 1 : 0) << "\n";
    d << "\n\n";
  }
  d.close();
  if (!d) {
    *why = "cannot write " + dir + "/fig6_flown.dat";
    return false;
  }
  std::ofstream g(dir + "/fig6_flown.gp");
  g << kTerminal << "set output 'fig6_flown.png'\n"
    << "set title 'Fig. 6: obstacles, mean car path (colour: speed, m/s), the car this run (grey), drones (dots: "
       "filming)'\nset xlabel 'x (m)'\nset ylabel 'y (m)'\nset size ratio -1\nset grid\nset key below\n"
    << "set palette rgb 33,13,10\nset cblabel 'car speed (m/s)'\n"
    << "plot 'fig6_flown.dat' index 0 with lines lw 3 lc rgb '#3050c0' title 'obstacles', "
    << "'' index 1 using 1:2:3 with lines lw 4 palette title 'mean path', "
    << "'' index 2 with lines lw 1 lc rgb '#909090' title 'car (run 1)'";
  const char* colours[] = {"#d02020", "#2060e0", "#20a040", "#a020c0", "#e08000", "#008080"};
  for (std::size_t k = 0; k < run.trace.size(); ++k) {
    const std::string c = colours[k % 6];
    g << ", '' index " << 3 + k << " with lines lw 2 lc rgb '" << c << "' title 'drone " << k + 1 << "', '' index "
      << 3 + k << " using 1:($3 > 0 ? $2 : 1/0) every 5 with points pt 7 ps 0.8 lc rgb '" << c << "' notitle";
  }
  g << "\n";
  g.close();
  if (!report::RunGnuplot(dir + "/fig6_flown.gp", why)) return false;
  pngs->push_back(dir + "/fig6_flown.png");
  return true;
}
}  // namespace

int RunSimulateVideography(int argc, char** argv) {
  CLI::App app{
      "Fly a videography scenario in one process (Ray et al. 2021): the shot assignment, then every "
      "drone's viewpoint MPC in closed loop; --runs N laps of the car (the paper's ten trials).",
      "swarmtrack simulate"};
  std::string scenario_path, json_path, plot_dir;
  std::vector<std::string> sets;
  int runs = 1;
  std::int64_t seed = -1;
  bool quiet = false;
  app.add_option("scenario", scenario_path, "videography scenario file (TOML, scenarios/videography/)")->required();
  app.add_option("--runs", runs, "trials (laps of the car), the paper flies 10")->check(CLI::Range(1, 1000));
  app.add_option("--seed", seed, "the scenario's seed (warm-up and trial laps)")->check(CLI::Range(0, 2147483647));
  app.add_option("--set", sets, "override a scenario field, e.g. --set mpc.max_iterations=10");
  app.add_option("--json", json_path, "write the report as one JSON object to FILE");
  double duration_s = 0.0;
  std::string trace_path;
  app.add_option("--duration", duration_s, "fly only the lap's first S seconds (default: the whole lap)")
      ->check(CLI::Range(0.0, 1e6));
  app.add_option("--trace", trace_path,
                 "write run 1's drone positions and viewpoints per step (CSV, %.17g: what the distributed run is "
                 "compared with) to FILE");
  app.add_option("--plot", plot_dir, "draw Fig. 5 (viewpoint against reference) and Fig. 6 (flown paths) into DIR");
  app.add_flag("--quiet", quiet, "no progress bar");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (seed >= 0) sets.push_back("seed=" + std::to_string(seed));
  vg::VideographyScenario sc;
  std::vector<std::string> errors;
  if (!vg::LoadVideographyScenario(scenario_path, sets, &sc, &errors)) {
    for (const auto& e : errors) std::cerr << "error: " << e << "\n";
    return 2;
  }
  vg::IlpOptions options;
  options.time_limit_s = sc.planner.time_limit_s;
  vg::Plan plan;
  std::string why;
  if (!vg::PlanShots(sc, options, &plan, &why)) {
    std::cerr << "error: " << scenario_path << ": " << why << "\n";
    return 2;
  }
  if (plan.result.assignment.empty()) {
    std::cerr << "swarmtrack simulate: no shot assignment to fly (" << vg::ToString(plan.result.status) << ")"
              << (plan.result.diagnosis.empty() ? "" : ": " + plan.result.diagnosis) << "\n";
    return 3;
  }
  vg::FlightParams fp;
  fp.mpc = sc.mpc;
  fp.duration_s = duration_s;
  const bool want_plots = !plot_dir.empty() || !trace_path.empty();
  std::vector<vg::TrialResult> results;
  report::ProgressBar bar("simulate " + sc.name, runs, !quiet);
  for (int k = 0; k < runs; ++k) {
    vg::TrialResult r;
    if (!vg::FlyTrial(sc, plan, fp, k, want_plots, &r, &why)) {
      std::cerr << "swarmtrack simulate: " << why << "\n";
      return 2;
    }
    results.push_back(std::move(r));
    bar.Update(k + 1);
  }
  bar.Finish();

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
  const double flown_s = duration_s > 0.0 ? std::min(duration_s, sc.target.lap_s) : sc.target.lap_s;
  const double speed = runs * flown_s / std::max(1e-9, wall);
  std::cout << "scenario            " << sc.name << " (" << sc.drones << " drones, " << sc.shots.size() << " shots, "
            << runs << " runs of " << sc.target.lap_s << " s)\n"
            << "plan                " << vg::ToString(plan.result.status) << ", objective " << plan.result.objective
            << "\n\n"
            << " shot drone start_s   psi err (deg)   theta err (deg)   rho err (m)      occluded\n";
  nlohmann::json j;
  j["scenario"] = sc.name;
  j["source"] = scenario_path;
  j["mode"] = "simulate";
  j["runs"] = runs;
  j["seed"] = sc.seed;
  j["drones"] = sc.drones;
  j["shots"] = nlohmann::json::array();
  std::cout << std::fixed;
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
    std::cout << std::setw(5) << o.shot + 1 << std::setw(6) << o.drone + 1 << std::setw(8) << std::setprecision(1)
              << o.start_s << std::setw(9) << std::setprecision(2) << a.mean << " ± " << std::setw(5) << a.std
              << std::setw(11) << b.mean << " ± " << std::setw(5) << b.std << std::setw(9) << c.mean << " ± "
              << std::setw(5) << c.std << std::setw(9) << d.mean << "\n";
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
  std::cout << std::setprecision(2) << "\nmin separation      " << min_sep << " m (safety radius "
            << sc.mpc.safety_radius_m << " m)\n"
            << "min clearance       " << min_clear << " m to the obstacles (margin " << sc.mpc.obstacle_margin_m
            << " m)\n"
            << "MPC solve           median " << Quantile(solve_ms, 0.5) << " ms, max " << Quantile(solve_ms, 1.0)
            << " ms wall (CPU median " << Quantile(solve_cpu_ms, 0.5) << " ms); budget " << sc.mpc.max_iterations
            << " iterations cut " << cuts << " of " << solves << " solves; " << failures << " failed\n"
            << "speed               " << speed << "x real time\n";
  if (!trace_path.empty()) {
    std::ofstream f(trace_path);
    f << vg::TraceCsv(results.front());
    if (!f) {
      std::cerr << "swarmtrack simulate: cannot write " << trace_path << "\n";
      return 1;
    }
  }
  if (!json_path.empty() && !report::WriteJsonFile(json_path, j, &why)) {
    std::cerr << "swarmtrack simulate: " << why << "\n";
    return 1;
  }
  if (!plot_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(plot_dir, ec);
    std::vector<std::string> pngs;
    if (!WriteFig5(plot_dir, sc, results, &pngs, &why) ||
        !WriteFig6Flown(plot_dir, sc, plan, results.front(), &pngs, &why)) {
      std::cerr << "swarmtrack simulate: plots: " << why << "\n";
      return 1;
    }
    for (const auto& p : pngs) std::cout << "plot                " << p << "\n";
  }
  return 0;
}

}  // namespace swarmtrack::cli
