// Reproduces §5 Experiments 1 and 2 of the flying-chameleons paper: four moving targets, 200
// steps of T_m = 0.5 s, strategies NaiveUniform, NaiveConvexHull, OptUniform, OptMinMax (plus
// the analytic approximation). Writes per-step metrics (CSV), the six panels of Figs. 13 / 15
// (SVG via gnuplot, if installed) and a table of time-averaged values.
//
//   chameleon_experiments OUT_DIR [SCENARIO_DIR] [--strict]
//
// --strict: exit 1 unless the paper's findings hold on our run (OptUniform lowest mean J_i,
// OptMinMax lowest max J_i, no solver failure) and the simulated vehicle flying Experiment 1
// (OptUniform, chameleon::RunInProcess: what `swarmtrack launch` reports) gives the README's J_i.
//
// The paper shows Figs. 13 and 15 only as plots, so there are no printed numbers to put beside
// ours; the table states the paper's qualitative findings and whether ours agree.

#include <CLI/CLI.hpp>

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "swarmtrack/chameleon/positioning.h"
#include "swarmtrack/chameleon/vehicle_model.h"

namespace ch = swarmtrack::chameleon;
namespace fs = std::filesystem;
using swarmtrack::kPi;
using swarmtrack::Vec2;
using swarmtrack::Vec3;

namespace {

struct Scenario {
  std::string name;
  int steps = 200;
  double dt = 0.5;
  ch::PositioningProblem base;
  std::vector<ch::TargetTrajectory> targets;
};

/// The experiment's targets and index parameters, read by the library's loader (the one reader of
/// chameleon scenarios: a typo is an error naming the key).
Scenario Load(const fs::path& file) {
  auto loaded = ch::LoadChameleonScenario(file.string());
  if (!loaded) throw std::runtime_error(loaded.error().message);
  const ch::ChameleonScenario& cs = loaded.value();
  Scenario s;
  s.name = cs.name;
  s.steps = cs.steps;
  s.dt = cs.vehicle.dt_s;
  s.base = cs.vehicle.base;
  s.targets = cs.targets;
  return s;
}

constexpr std::array<ch::Strategy, 5> kStrategies{ch::Strategy::kNaiveUniform, ch::Strategy::kNaiveConvexHull,
                                                  ch::Strategy::kOptUniform, ch::Strategy::kOptMinMax,
                                                  ch::Strategy::kAnalytic};
constexpr std::array<const char*, 5> kPaperNames{"NaiveUniform", "NaiveConvexHull", "OptUniform", "OptMinMax",
                                                 "Analytic(approx)"};
constexpr std::array<const char*, 6> kPanels{"mean d/f", "max d/f", "mean gamma [deg]", "max gamma [deg]",
                                             "mean J_i", "max J_i"};

using Row = std::array<double, 6>;

// The README's figures for the simulated vehicle on Experiment 1 (time-averaged over the run).
constexpr double kReadmeVehicleMeanJ = 0.0795;
constexpr double kReadmeVehicleMaxJ = 0.140;

int Run(const Scenario& sc, const fs::path& out, std::ostream& report, bool* findings_hold) {
  std::vector<std::vector<Row>> series(kStrategies.size());
  std::vector<Vec3> prev(kStrategies.size(), Vec3::Constant(swarmtrack::kNaN));
  std::ofstream csv(out / (sc.name + "_metrics.csv"));
  csv << "step,t_s,strategy,x,y,z,mean_optical_range,max_optical_range,mean_gamma_deg,max_gamma_deg,mean_j,max_j\n";
  std::ofstream traj(out / (sc.name + "_targets.csv"));
  traj << "step,t_s,target,x,y\n";
  int failures = 0;
  for (int k = 0; k < sc.steps; ++k) {
    const double t = k * sc.dt;
    ch::PositioningProblem pb = sc.base;
    pb.targets.clear();
    for (std::size_t i = 0; i < sc.targets.size(); ++i) {
      pb.targets.push_back(sc.targets[i].At(t));
      traj << k << "," << t << "," << i + 1 << "," << pb.targets.back().x() << "," << pb.targets.back().y() << "\n";
    }
    for (std::size_t s = 0; s < kStrategies.size(); ++s) {
      ch::SolveOptions o;
      if (prev[s].allFinite()) o.initial_guess = prev[s];  // the previous reference, as on board
      const auto r = ch::SolvePositioning(pb, kStrategies[s], o);
      if (r.status != ch::ErrorCode::kOk) {
        ++failures;
        std::cerr << sc.name << " step " << k << " " << ch::StrategyName(kStrategies[s]) << ": "
                  << ch::StatusName(r.status) << " " << r.message << "\n";
      }
      prev[s] = r.position;
      const auto m = ch::Summarise(ch::EvaluateTargets(pb, r.position));
      const Row row{m.mean_optical_range, m.max_optical_range, swarmtrack::RadToDeg(m.mean_verticality_rad),
                    swarmtrack::RadToDeg(m.max_verticality_rad), m.mean_j, m.max_j};
      series[s].push_back(row);
      csv << k << "," << t << "," << ch::StrategyName(kStrategies[s]) << "," << r.position.x() << ","
          << r.position.y() << "," << r.position.z();
      for (double v : row) csv << "," << v;
      csv << "\n";
    }
  }
  // Per-strategy data files for gnuplot.
  for (std::size_t s = 0; s < kStrategies.size(); ++s) {
    std::ofstream d(out / (sc.name + "_" + std::string(ch::StrategyName(kStrategies[s])) + ".dat"));
    for (int k = 0; k < sc.steps; ++k) {
      d << k * sc.dt;
      for (double v : series[s][static_cast<std::size_t>(k)]) d << " " << v;
      d << "\n";
    }
  }
  // Time averages.
  std::vector<Row> avg(kStrategies.size(), Row{});
  for (std::size_t s = 0; s < kStrategies.size(); ++s) {
    for (const auto& r : series[s])
      for (std::size_t c = 0; c < 6; ++c) avg[s][c] += r[c] / sc.steps;
  }
  report << std::defaultfloat << "\n## " << sc.name << " (time averages over " << sc.steps << " steps of " << sc.dt << " s)\n\n";
  report << "| strategy |";
  for (const char* p : kPanels) report << " " << p << " |";
  report << "\n|---|---|---|---|---|---|---|\n";
  for (std::size_t s = 0; s < kStrategies.size(); ++s) {
    report << "| " << kPaperNames[s] << " |" << std::fixed;
    for (std::size_t c = 0; c < 6; ++c)
      report << " " << std::setprecision(c < 2 ? 0 : (c < 4 ? 2 : 4)) << avg[s][c] << " |";
    report << "\n";
  }
  report << "| paper (Fig. " << (sc.name == "experiment2" ? "15" : "13")
         << ") | plot only | plot only | plot only | plot only | plot only | plot only |\n\n";
  // The paper's qualitative findings, checked on our run.
  const bool uni_best_mean = avg[2][4] <= std::min({avg[0][4], avg[1][4], avg[3][4]}) * (1 + 1e-9);
  const bool mm_best_max = avg[3][5] <= std::min({avg[0][5], avg[1][5], avg[2][5]}) * (1 + 1e-9);
  const double naive_gap = std::abs(avg[0][4] - avg[1][4]) / avg[0][4];
  report << "- OptUniform has the lowest time-averaged mean J_i: " << (uni_best_mean ? "yes" : "NO") << "\n";
  report << "- OptMinMax has the lowest time-averaged max J_i: " << (mm_best_max ? "yes" : "NO") << "\n";
  report << "- NaiveUniform vs NaiveConvexHull, relative difference in mean J_i: " << std::setprecision(3)
         << naive_gap << " (paper Exp. 1: \"very close to each other\")\n";
  report << "- solver failures: " << failures << "\n";
  *findings_hold = *findings_hold && uni_best_mean && mm_best_max && failures == 0;

  // gnuplot script: the six panels as in the paper's figure.
  const fs::path gp = out / (sc.name + ".gp");
  {
    std::ofstream g(gp);
    g << "set terminal svg size 1200,1100 dynamic font 'Helvetica,11'\n";
    g << "set output '" << (out / (sc.name + "_panels.svg")).string() << "'\n";
    g << "set multiplot layout 3,2 title '" << sc.name << ": instantaneous mean and max over targets'\n";
    g << "set key top right font ',9'\nset grid\nset xlabel 't [s]'\n";
    for (std::size_t c = 0; c < 6; ++c) {
      g << "set title '" << "abcdef"[c] << ") " << kPanels[c] << "'\n";
      if (c >= 4) g << "set logscale y\n"; else g << "unset logscale y\n";
      g << "plot ";
      for (std::size_t s = 0; s < 4; ++s) {
        g << (s ? ", " : "") << "'" << (out / (sc.name + "_" + std::string(ch::StrategyName(kStrategies[s])) + ".dat")).string()
          << "' using 1:" << c + 2 << " with lines lw 1.5 title '" << kPaperNames[s] << "'";
      }
      g << "\n";
    }
    g << "unset multiplot\n";
    // Trajectories (Fig. 12).
    g << "set terminal svg size 700,600\nset output '" << (out / (sc.name + "_trajectories.svg")).string() << "'\n";
    g << "unset logscale y\nset size ratio -1\nset title '" << sc.name << " target trajectories'\nset xlabel 'x [m]'\nset ylabel 'y [m]'\n";
    g << "set datafile separator ','\nplot ";
    for (std::size_t i = 0; i < sc.targets.size(); ++i)
      g << (i ? ", " : "") << "'" << (out / (sc.name + "_targets.csv")).string() << "' using ($3==" << i + 1
        << "?$4:1/0):5 with lines lw 2 title 'target " << i + 1 << "'";
    g << "\n";
  }
  const std::string cmd = "gnuplot '" + gp.string() + "' 2>/dev/null";
  if (std::system(cmd.c_str()) != 0) report << "- (gnuplot not available: plots not rendered; script in " << gp << ")\n";
  return failures;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Reproduces Experiments 1 and 2 of the flying-chameleons paper (tables, CSV, plots)."};
  std::string out_arg;
  std::string dir_arg = SWARMTRACK_CHAMELEON_SCENARIOS;
  bool strict = false;
  app.add_option("OUT_DIR", out_arg, "folder for the tables, CSV files and plots")->required();
  app.add_option("SCENARIO_DIR", dir_arg, "folder with experiment1.toml and experiment2.toml");
  app.add_flag("--strict", strict, "exit 1 when a finding or a figure the README states does not hold");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  const fs::path out = out_arg;
  const fs::path dir = dir_arg;
  std::error_code ec;
  fs::create_directories(out, ec);
  std::ostringstream report;
  report << "# Flying chameleons, §5 experiments\n";
  int failures = 0;
  bool findings_hold = true;
  for (const char* name : {"experiment1.toml", "experiment2.toml"}) {
    try {
      failures += Run(Load(dir / name), out, report, &findings_hold);
    } catch (const std::exception& e) {
      std::cerr << "chameleon_experiments: " << (dir / name).string() << ": " << e.what() << "\n";
      return 2;
    }
  }
  // The simulated vehicle (noisy cameras, gimbals, allocation) on Experiment 1, as `launch` flies it.
  bool vehicle_ok = false;
  {
    const std::string path = (dir / "experiment1.toml").string();
    auto loaded = ch::LoadChameleonScenario(path);
    if (!loaded) {
      std::cerr << "chameleon_experiments: " << path << ": " << loaded.error().message << "\n";
      return 2;
    }
    ch::ChameleonScenario& sc = loaded.value();
    const auto records = ch::RunInProcess(sc, sc.steps);
    double mean = 0.0;
    double max = 0.0;
    for (const auto& r : records) {
      mean += r.truth_metrics.mean_j / static_cast<double>(records.size());
      max += r.truth_metrics.max_j / static_cast<double>(records.size());
    }
    // 2 %: the README rounds to three figures; the run is deterministic for the scenario's seed.
    vehicle_ok = std::abs(mean - kReadmeVehicleMeanJ) <= 0.02 * kReadmeVehicleMeanJ &&
                 std::abs(max - kReadmeVehicleMaxJ) <= 0.02 * kReadmeVehicleMaxJ;
    report << "\n## experiment1, simulated vehicle (" << ch::StrategyName(sc.vehicle.strategy) << ", "
           << records.size() << " steps, time-averaged)\n\n"
           << std::setprecision(4) << "- mean J_i " << mean << " (README: " << kReadmeVehicleMeanJ << "), max J_i "
           << max << " (README: " << kReadmeVehicleMaxJ << "): " << (vehicle_ok ? "met" : "NOT MET") << "\n";
  }
  report << "- paper's findings hold: " << (findings_hold ? "yes" : "NO") << "\n";
  std::ofstream(out / "table.md") << report.str();
  std::cout << report.str();
  if (failures != 0) return 1;
  return strict && !(findings_hold && vehicle_ok) ? 1 : 0;
}
