// videography_bench: the shot-assignment ILP (6) of Ray et al. 2021 on CBC.
//  - the paper's size, 9 shots x 20 sampled starts x 2 drones (scenarios/videography/paper-nine-shots.toml):
//    target <= 1 s to the proven optimum here (paper: "under thirty seconds on a laptop");
//  - sweeps over shots (9..40), samples per shot (10..40) and drones (2..6), one at a time around the
//    paper's size, on synthetic shot lists (windows spread over a lap of 10 s per shot);
//  - beside each, a greedy baseline's cost (SolveGreedy) to show what the ILP buys.
// Prints a table and one JSON object (also to --json FILE). --strict asserts the 1 s target.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "swarmtrack/videography/scenario.h"

namespace vg = swarmtrack::videography;

namespace {

struct Row {
  std::string sweep;
  int shots = 0, samples = 0, drones = 0;
  int variables = 0, constraints = 0;
  double build_s = 0.0, solve_s = 0.0;  // solve = SolveIlp (edges, H_trans, CBC) median over repeats
  std::string status;
  double objective = 0.0, bound = 0.0, greedy = 0.0;
  std::string greedy_status;
};

// `n` synthetic shots over a lap of 10 s per shot (at least the base lap), windows of 20 s.
vg::VideographyScenario Synthetic(const vg::VideographyScenario& base, int n) {
  vg::VideographyScenario s = base;
  if (n == static_cast<int>(base.shots.size())) return s;
  s.target.lap_s = std::max(base.target.lap_s, 10.0 * n);
  s.shots.clear();
  swarmtrack::Rng rng(swarmtrack::DeriveSeed(base.seed, {0x62656e6368ULL, static_cast<std::uint64_t>(n)}));
  for (int i = 0; i < n; ++i) {
    vg::Shot shot;
    shot.theta_rad = swarmtrack::DegToRad(rng.Uniform(10, 45));
    shot.psi_rad = swarmtrack::DegToRad(rng.Uniform(-180, 180));
    shot.rho_m = rng.Uniform(3, 6);
    shot.tau_s = std::round(rng.Uniform(4, 6) * 2) / 2;
    const double centre = (i + 0.5) * s.target.lap_s / n;
    shot.t0_s = std::max(0.0, centre - 10.0);
    shot.tf_s = std::min(s.target.lap_s, centre + 10.0);
    s.shots.push_back(shot);
  }
  return s;
}

Row Measure(const std::string& sweep, vg::VideographyScenario s, int samples, int drones, int repeats,
            double time_limit_s) {
  s.planner.samples_per_shot = samples;
  s.drones = drones;
  Row row;
  row.sweep = sweep;
  row.shots = static_cast<int>(s.shots.size());
  row.samples = samples;
  row.drones = drones;
  auto built = vg::BuildProblem(s);
  if (!built) {
    row.status = "error: " + built.error().message;
    return row;
  }
  const vg::Plan plan = std::move(built).value();
  row.build_s = plan.heuristic_time_s;
  std::vector<double> times;
  vg::AssignmentResult r;
  vg::IlpOptions o;
  o.time_limit_s = time_limit_s;
  for (int k = 0; k < repeats; ++k) {
    r = vg::SolveIlp(plan.problem, o);
    times.push_back(r.solve_time_s);
    if (r.status != vg::AssignmentStatus::kOptimal && r.status != vg::AssignmentStatus::kInfeasible) break;
  }
  std::sort(times.begin(), times.end());
  row.solve_s = times[times.size() / 2];
  row.status = vg::ToString(r.status);
  row.variables = r.variables;
  row.constraints = r.constraints;
  row.objective = r.objective;
  row.bound = r.best_bound;
  const vg::AssignmentResult g = vg::SolveGreedy(plan.problem);
  row.greedy_status = g.status == vg::AssignmentStatus::kOptimal ? "ok" : "failed";
  row.greedy = g.objective;
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Shot-assignment ILP benchmark (Ray et al. 2021, §III-D) on CBC", "videography_bench"};
  std::string scenario = std::string(SWARMTRACK_SOURCE_DIR) + "/scenarios/videography/paper-nine-shots.toml";
  std::string json_path;
  bool strict = false, quick = false;
  int repeats = 3;
  double time_limit_s = 30.0;
  app.add_option("--scenario", scenario, "base scenario (default: the paper's set-up)");
  app.add_option("--json", json_path, "also write the JSON object to FILE");
  app.add_option("--repeats", repeats, "solves per cell (median reported)")->check(CLI::Range(1, 100));
  app.add_option("--time-limit", time_limit_s, "ILP time limit per solve, s")->check(CLI::Range(0.1, 3600.0));
  app.add_flag("--quick", quick, "only the paper's size (smoke run)");
  app.add_flag("--strict", strict, "fail unless the paper's size solves to the proven optimum in <= 1 s");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  vg::VideographyScenario base;
  auto loaded = vg::LoadVideographyScenario(scenario, {});
  if (!loaded) {
    for (const auto& e : loaded.error().Lines()) std::cerr << "error: " << e << "\n";
    return 2;
  }
  base = std::move(loaded).value();
  std::vector<Row> rows;
  rows.push_back(Measure("paper", base, 20, 2, repeats, time_limit_s));
  if (!quick) {
    for (int n : {15, 20, 30, 40}) rows.push_back(Measure("shots", Synthetic(base, n), 20, 2, 1, time_limit_s));
    for (int p : {10, 30, 40}) rows.push_back(Measure("samples", base, p, 2, 1, time_limit_s));
    for (int d : {3, 4, 5, 6}) rows.push_back(Measure("drones", base, 20, d, 1, time_limit_s));
    rows.push_back(Measure("all", Synthetic(base, 20), 40, 4, 1, time_limit_s));
  }
  std::cout << " sweep    shots samples drones  variables constraints  status        solve_s  objective  greedy   "
               "greedy/ilp\n";
  nlohmann::json j;
  j["paper_solve_s"] = "< 30 (9 shots x 20 samples x 2 drones, laptop i7-9750H)";
  j["target_solve_s"] = 1.0;
  j["rows"] = nlohmann::json::array();
  for (const Row& r : rows) {
    const bool both = r.status == "optimal" && r.greedy_status == "ok" && r.objective > 0;
    std::cout << " " << std::left << std::setw(8) << r.sweep << std::right << std::setw(6) << r.shots << std::setw(8)
              << r.samples << std::setw(7) << r.drones << std::setw(11) << r.variables << std::setw(12) << r.constraints
              << "  " << std::left << std::setw(12) << r.status << std::right << std::fixed << std::setprecision(3)
              << std::setw(9) << r.solve_s << std::setw(11) << r.objective << std::setw(8)
              << (r.greedy_status == "ok" ? r.greedy : 0.0) << std::setw(10)
              << (both ? std::to_string(r.greedy / r.objective).substr(0, 5)
                       : std::string(r.greedy_status == "ok" ? "-" : "failed"))
              << (r.sweep == "paper" ? "   (paper: < 30 s on a laptop)" : "") << "\n";
    j["rows"].push_back({{"sweep", r.sweep},
                         {"shots", r.shots},
                         {"samples", r.samples},
                         {"drones", r.drones},
                         {"ilp_variables", r.variables},
                         {"ilp_constraints", r.constraints},
                         {"status", r.status},
                         {"heuristic_s", r.build_s},
                         {"solve_time_s", r.solve_s},
                         {"objective", r.objective},
                         {"best_bound", r.bound},
                         {"greedy_status", r.greedy_status},
                         {"greedy_objective", r.greedy}});
  }
  std::cout << j.dump(2) << "\n";
  if (!json_path.empty()) std::ofstream(json_path) << j.dump(2) << "\n";
  if (strict) {
    const Row& p = rows.front();
    if (p.status != "optimal" || p.solve_s > 1.0) {
      std::cerr << "videography_bench --strict: the paper's size took " << p.solve_s << " s (" << p.status
                << "), target <= 1 s to the proven optimum\n";
      return 1;
    }
  }
  return 0;
}
