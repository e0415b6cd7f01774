// Benchmarks of the bearing-only tracking paper (Andreetto et al. 2018), ours beside the paper's:
//   a. RMSE against the number of UAVs, static and dynamic, figure-eight target (Fig. 4)
//   b. constant-velocity target, v = 0..8 m/s, n = 5 (§6.1.2 numbers)
//   c. rendezvous, static and man-like targets (Figs. 5-6)
//   d. simulation speed, n = 12, one thread
// Prints a table per benchmark and one JSON object (also written to OUT/tracking_benchmarks.json),
// and draws the figures into OUT with gnuplot.

#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "swarmtrack/report/plots.h"
#include "swarmtrack/report/progress.h"
#include "swarmtrack/report/report.h"
#include "swarmtrack/scenario/scenario.h"
#include "swarmtrack/sim/monte_carlo.h"

namespace fs = std::filesystem;
using swarmtrack::report::Number;
using swarmtrack::scenario::Override;
using swarmtrack::scenario::Scenario;

namespace {

struct Context {
  fs::path scenarios;
  fs::path out;
  int runs = 50;
  std::uint64_t seed = 1;
  bool plots = true;
  bool all_targets_met = true;
};

Scenario Load(const Context& c, const std::string& name, const std::vector<Override>& overrides) {
  auto loaded = swarmtrack::scenario::LoadScenario((c.scenarios / (name + ".toml")).string(), overrides);
  if (!loaded) {
    for (const auto& e : loaded.error().Lines()) std::cerr << "error: " << e << "\n";
    std::exit(2);
  }
  return std::move(loaded).value();
}

swarmtrack::sim::BatchReport Batch(const Context& c, const Scenario& s, const std::string& label, int runs = -1) {
  swarmtrack::sim::BatchOptions o;
  o.runs = runs > 0 ? runs : c.runs;
  o.seed = c.seed;
  swarmtrack::report::ProgressBar bar(label, o.runs);
  o.progress = [&](int done, int) { bar.Update(done); };
  auto r = swarmtrack::sim::RunBatch(s, o);
  bar.Finish();
  return r;
}

std::string F(double v, int p = 3) {
  if (!std::isfinite(v)) return "-";
  std::ostringstream s;
  s << std::fixed << std::setprecision(p) << v;
  return s.str();
}

void Check(Context& c, nlohmann::json& targets, const std::string& what, bool ok, const std::string& detail) {
  targets.push_back({{"target", what}, {"met", ok}, {"detail", detail}});
  std::cout << (ok ? "  [met]     " : "  [NOT MET] ") << what << ": " << detail << "\n";
  if (!ok) c.all_targets_met = false;
}

void Plot(const Context& c, const std::string& script) {
  if (!c.plots) return;
  if (const auto drawn = swarmtrack::report::RunGnuplot((c.out / script).string()); !drawn.ok())
    std::cerr << "plot: " << drawn.error().message << "\n";
}

nlohmann::json BenchmarkA(Context& c, nlohmann::json& targets) {
  std::cout << "\n== a. RMSE of |p_hat - p| for t > 20 s against n (Fig. 4), figure-eight, " << c.runs << " runs\n";
  std::cout << " n   static RMSE [m]  dynamic RMSE [m]  static steady [s]  dynamic steady [s]\n";
  nlohmann::json rows = nlohmann::json::array();
  std::ofstream dat(c.out / "rmse_vs_n.dat");
  dat << "# n static_rmse dynamic_rmse static_steady dynamic_steady\n";
  std::map<int, std::pair<swarmtrack::sim::BatchReport, swarmtrack::sim::BatchReport>> by_n;
  for (int n = 1; n <= 12; ++n) {
    const std::string v = std::to_string(n);
    auto st = Batch(c, Load(c, "tracking-eight", {{"vehicles", v}, {"estimator", "static"}}), "a: n=" + v + " static");
    auto dy = Batch(c, Load(c, "tracking-eight", {{"vehicles", v}, {"estimator", "dynamic"}}), "a: n=" + v + " dynamic");
    std::cout << std::setw(2) << n << "   " << std::setw(14) << F(st.rmse_m) << "  " << std::setw(16) << F(dy.rmse_m)
              << "  " << std::setw(17) << F(st.steady_state_time_s, 2) << "  " << std::setw(18)
              << F(dy.steady_state_time_s, 2) << "\n";
    dat << n << " " << F(st.rmse_m, 5) << " " << F(dy.rmse_m, 5) << " " << F(st.steady_state_time_s, 3) << " "
        << F(dy.steady_state_time_s, 3) << "\n";
    rows.push_back({{"vehicles", n},
                    {"static_rmse_m", Number(st.rmse_m)},
                    {"dynamic_rmse_m", Number(dy.rmse_m)},
                    {"static_converged_fraction", st.converged_fraction},
                    {"dynamic_converged_fraction", dy.converged_fraction},
                    {"static_steady_state_s", Number(st.steady_state_time_s)},
                    {"dynamic_steady_state_s", Number(dy.steady_state_time_s)}});
    by_n[n] = {st, dy};
  }
  dat.close();
  {
    std::ofstream g(c.out / "rmse_vs_n.gp");
    g << "set terminal pngcairo size 900,600 enhanced font 'sans,11'\nset output 'rmse_vs_n.png'\nset grid\n"
         "set title 'RMSE of the tracking error against the number of UAVs (cf. Fig. 4)'\n"
         "set xlabel 'number of UAVs'\nset ylabel 'RMSE [m]'\nset xrange [0.5:12.5]\nset logscale y\n"
         "plot 'rmse_vs_n.dat' using 1:2 with linespoints dt 4 lw 2 title 'static', "
         "'' using 1:3 with linespoints lw 2 title 'dynamic'\n";
  }
  Plot(c, "rmse_vs_n.gp");
  if (c.plots) {
    // One sample run: target and estimate over time, trajectories, error (n = 5, dynamic).
    const Scenario s = Load(c, "tracking-eight", {{"vehicles", "5"}});
    swarmtrack::sim::Simulation sim(s, swarmtrack::sim::RunSeed(c.seed, 0), true);
    sim.RunToEnd();
    if (const auto drawn = swarmtrack::report::WriteRunPlots((c.out / "tracking-eight").string(), s, sim.trace(),
                                                             sim.errors(), nullptr);
        !drawn.ok()) {
      std::cerr << "plot: " << drawn.error().message << "\n";
    }
  }
  const double d5 = by_n[5].second.rmse_m;
  const double s12 = by_n[12].first.rmse_m;
  Check(c, targets, "a: dynamic at n=5 no worse than static at n=12 (paper's headline)", d5 <= s12,
        "dynamic n=5 " + F(d5) + " m vs static n=12 " + F(s12) + " m (ratio " + F(d5 / s12, 2) + ")");
  // The figures the README states (50 runs; 10 % margin for another seed or run count).
  Check(c, targets, "a: dynamic RMSE at n=5 as the README states (0.23 m)", d5 <= 1.1 * 0.23,
        F(d5) + " m (bound " + F(1.1 * 0.23) + " m)");
  Check(c, targets, "a: static RMSE at n=12 as the README states (0.39 m)", s12 <= 1.1 * 0.39,
        F(s12) + " m (bound " + F(1.1 * 0.39) + " m)");
  const double t3 = std::max(by_n[3].first.steady_state_time_s, by_n[3].second.steady_state_time_s);
  const double t12 = std::max(by_n[12].first.steady_state_time_s, by_n[12].second.steady_state_time_s);
  Check(c, targets, "a: steady state within 4 s for n=3 (paper: < 4 s)", t3 <= 4.0, "median " + F(t3, 2) + " s");
  Check(c, targets, "a: steady state within 1 s for n=12 (paper: < 1 s)", t12 <= 1.0, "median " + F(t12, 2) + " s");
  return rows;
}

nlohmann::json BenchmarkB(Context& c, nlohmann::json& targets) {
  std::cout << "\n== b. constant-velocity target, n = 5, " << c.runs << " runs (paper: §6.1.2)\n";
  std::cout << " v [m/s]  static ours  static paper  dynamic ours  dynamic paper\n";
  // The paper states the end points (0.27 -> 0.90 m static, 0.25 -> 0.62 m dynamic) and that the
  // dynamic RMSE grows almost linearly; between the end points its value is our linear reading.
  auto paper_static = [](double v) { return 0.27 + (0.90 - 0.27) * v / 8.0; };
  auto paper_dynamic = [](double v) { return 0.25 + (0.62 - 0.25) * v / 8.0; };
  nlohmann::json rows = nlohmann::json::array();
  std::ofstream dat(c.out / "rmse_vs_speed.dat");
  bool all_ok = true;
  std::string worst;
  for (double v : {0.0, 2.0, 4.0, 6.0, 8.0}) {
    const std::string sv = F(v, 0);
    auto st = Batch(c, Load(c, "tracking-linear", {{"target.speed", sv}, {"estimator", "static"}}), "b: v=" + sv + " static");
    auto dy = Batch(c, Load(c, "tracking-linear", {{"target.speed", sv}, {"estimator", "dynamic"}}), "b: v=" + sv + " dynamic");
    const bool endpoint = v == 0.0 || v == 8.0;
    std::cout << std::setw(8) << sv << "  " << std::setw(11) << F(st.rmse_m) << "  " << std::setw(12)
              << (F(paper_static(v), 2) + (endpoint ? " " : "*")) << "  " << std::setw(12) << F(dy.rmse_m) << "  "
              << std::setw(13) << (F(paper_dynamic(v), 2) + (endpoint ? " " : "*")) << "\n";
    dat << v << " " << F(st.rmse_m, 5) << " " << F(dy.rmse_m, 5) << " " << paper_static(v) << " " << paper_dynamic(v) << "\n";
    rows.push_back({{"speed_mps", v},
                    {"static_rmse_m", Number(st.rmse_m)},
                    {"static_paper_m", paper_static(v)},
                    {"dynamic_rmse_m", Number(dy.rmse_m)},
                    {"dynamic_paper_m", paper_dynamic(v)},
                    {"paper_value_interpolated", !endpoint}});
    if (!(st.rmse_m <= paper_static(v)) || !(dy.rmse_m <= paper_dynamic(v))) {
      all_ok = false;
      worst += " v=" + sv;
    }
  }
  std::cout << "  (* the paper gives only the end points; in between, its values are read as linear)\n";
  dat.close();
  {
    std::ofstream g(c.out / "rmse_vs_speed.gp");
    g << "set terminal pngcairo size 900,600 enhanced font 'sans,11'\nset output 'rmse_vs_speed.png'\nset grid\n"
         "set title 'Constant-velocity target, n = 5: ours and the paper'\nset xlabel 'target speed [m/s]'\n"
         "set ylabel 'RMSE [m]'\nset key left top\n"
         "plot 'rmse_vs_speed.dat' using 1:2 with linespoints lw 2 title 'static (ours)', "
         "'' using 1:3 with linespoints lw 2 title 'dynamic (ours)', "
         "'' using 1:4 with lines dt 2 title 'static (paper)', '' using 1:5 with lines dt 2 title 'dynamic (paper)'\n";
  }
  Plot(c, "rmse_vs_speed.gp");
  Check(c, targets, "b: RMSE at or below the paper's at every speed, both algorithms", all_ok,
        all_ok ? "all 10 cells" : "above at" + worst);
  return rows;
}

nlohmann::json BenchmarkC(Context& c, nlohmann::json& targets) {
  std::cout << "\n== c. rendezvous, 200 x 200 m, r = 15 m, R_max = 30 m, C_r = 30 m, dt = 1 s, " << c.runs << " runs\n";
  std::cout << " target     converged  time to circle [s] (median)  RMSE [m]\n";
  nlohmann::json rows = nlohmann::json::array();
  for (const char* name : {"rendezvous-static", "rendezvous-manlike"}) {
    const Scenario s = Load(c, name, {});
    auto r = Batch(c, s, std::string("c: ") + name);
    std::cout << " " << std::setw(9) << (std::string(name) == "rendezvous-static" ? "static" : "man-like") << "  "
              << std::setw(8) << F(100.0 * r.converged_fraction, 1) << "%  " << std::setw(27)
              << F(r.convergence_time_s, 1) << "  " << F(r.rmse_m) << "\n";
    rows.push_back(swarmtrack::report::ToJson(r));
    rows.back().erase("per_run");
    Check(c, targets, std::string("c: every run converges (") + name + ")", r.converged_fraction == 1.0,
          F(100.0 * r.converged_fraction, 1) + " % of runs");
    if (c.plots) {
      swarmtrack::sim::Simulation sim(s, swarmtrack::sim::RunSeed(c.seed, 0), true);
      sim.RunToEnd();
      if (const auto drawn =
              swarmtrack::report::WriteRunPlots((c.out / name).string(), s, sim.trace(), sim.errors(), nullptr);
          !drawn.ok()) {
        std::cerr << "plot: " << drawn.error().message << "\n";
      }
    }
  }
  return rows;
}

nlohmann::json BenchmarkD(Context& c, nlohmann::json& targets) {
  std::cout << "\n== d. speed: simulated seconds per wall second, n = 12, one thread (figure-eight, 60 s)\n";
  nlohmann::json rows = nlohmann::json::array();
  double dynamic_speed = 0.0;
  for (const char* est : {"static", "dynamic"}) {
    auto r = Batch(c, Load(c, "tracking-eight", {{"vehicles", "12"}, {"estimator", est}}), std::string("d: ") + est, 10);
    std::cout << " " << std::setw(8) << est << "  " << F(r.speed_x_realtime, 0) << " x real time\n";
    rows.push_back({{"estimator", est}, {"speed_x_realtime", r.speed_x_realtime}, {"wall_s", r.wall_s}});
    if (std::string(est) == "dynamic") dynamic_speed = r.speed_x_realtime;
  }
  Check(c, targets, "d: at least 1000x real time with 12 UAVs (dynamic, the slower one)", dynamic_speed >= 1000.0,
        F(dynamic_speed, 0) + "x");
  return rows;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Benchmarks of the bearing-only tracking paper, ours beside the paper's numbers."};
  Context c;
  std::string only = "abcd";
  std::string scenarios;
  std::string out = "tracking-benchmarks";
  bool no_plots = false;
  bool strict = false;
  app.add_option("--runs", c.runs, "Monte-Carlo runs per cell (the paper: 50)")->check(CLI::Range(1, 10000));
  app.add_option("--seed", c.seed, "root seed");
  app.add_option("--only", only, "which benchmarks, e.g. 'ab'");
  app.add_option("--scenarios", scenarios, "folder with tracking-eight.toml etc. (default: the source tree's)");
  app.add_option("--out", out, "folder for the JSON and the figures");
  app.add_flag("--no-plots", no_plots, "skip gnuplot");
  app.add_flag("--strict", strict, "exit 1 when a target is not met");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // --help is not an error; every bad argument exits 2
  }
  c.scenarios = scenarios.empty() ? fs::path(SWARMTRACK_SOURCE_DIR) / "scenarios" / "paper" : fs::path(scenarios);
  c.out = out;
  c.plots = !no_plots && swarmtrack::report::GnuplotAvailable();
  fs::create_directories(c.out);

  nlohmann::json j;
  nlohmann::json targets = nlohmann::json::array();
  j["runs"] = c.runs;
  j["seed"] = c.seed;
  if (only.find('a') != std::string::npos) j["a_rmse_vs_vehicles"] = BenchmarkA(c, targets);
  if (only.find('b') != std::string::npos) j["b_constant_velocity"] = BenchmarkB(c, targets);
  if (only.find('c') != std::string::npos) j["c_rendezvous"] = BenchmarkC(c, targets);
  if (only.find('d') != std::string::npos) j["d_speed"] = BenchmarkD(c, targets);
  j["targets"] = targets;
  j["all_targets_met"] = c.all_targets_met;
  std::ofstream(c.out / "tracking_benchmarks.json") << j.dump(2) << "\n";
  std::cout << "\n" << j.dump() << "\n";
  std::cout << "figures and JSON in " << fs::absolute(c.out).string() << "\n";
  return strict && !c.all_targets_met ? 1 : 0;
}
