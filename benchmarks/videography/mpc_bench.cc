// videography_mpc_bench: the viewpoint MPC (§IV) per control step, N = 20, on the paper's flight.
// Flies scenarios/videography/paper-nine-shots.toml in process (plan-shots' assignment, then each
// drone's MPC in closed loop, the car driving a fresh lap) and reports per MPC solve: wall and
// thread-CPU time (median, p90, max), iterations budget cuts and failures; and the flight's speed
// against real time, on the wall clock and on the process' CPU time (what an idle core gives; on a
// shared host the wall figures include waiting for a core, so the 1-minute load average is printed
// beside them). Targets (issue 8): median solve <= 10 ms (the paper cuts its iterate at 40 ms),
// flight >= 50x real time. Prints a table and one JSON object (also to --json FILE). --strict
// asserts the bounds the README states: solve wall median <= 10 ms and p90 <= 40 ms, CPU median
// <= 2 ms, p90 <= 4 ms, max <= 10 ms, no failure, and the flight >= 35x real time in CPU time and
// >= 25x on the wall clock (50x is reached on this host only when a core is free: the wall figure
// depends on the host's load, so the bound asserted is what holds up to load ~20 on 2 cores).

#include <time.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "swarmtrack/videography/flight.h"
#include "swarmtrack/videography/scenario.h"

namespace vg = swarmtrack::videography;

namespace {
double ProcessCpuS() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
double Load1() {
  double l[1] = {0.0};
  return getloadavg(l, 1) == 1 ? l[0] : -1.0;
}

// What --strict asserts (the README's figures).
// Measured at host load 9-21 on 2 cores (README), drones on a thread each / in turn:
constexpr double kMedianWallMs = 10.0;   // issue 8's target; measured 1.0-1.2 / 0.8-1.3 ms
constexpr double kPaperBudgetMs = 40.0;  // the paper's iterate cut; bounds the wall p90 (measured 2-9 ms)
constexpr double kMedianCpuMs = 2.0;     // measured 0.9 / 0.8-0.9 ms
constexpr double kP90CpuMs = 4.0;        // measured 1.8 / 1.6-1.9 ms
constexpr double kMaxCpuMs = 10.0;       // measured 2.8 / 2.7-4.5 ms
constexpr double kMinSpeedCpu = 35.0;    // measured 42-43x / 47-53x
constexpr double kMinSpeedWall = 25.0;   // measured 42-53x / 28-53x

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(
      std::min<double>(static_cast<double>(v.size() - 1), std::round(q * static_cast<double>(v.size() - 1))));
  return v[i];
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Viewpoint MPC benchmark (Ray et al. 2021, §IV) on Ceres: per-step solve time, N = 20",
               "videography_mpc_bench"};
  std::string scenario = std::string(SWARMTRACK_SOURCE_DIR) + "/scenarios/videography/paper-nine-shots.toml";
  std::string json_path;
  bool strict = false, in_turn = false;
  int trials = 1, max_iterations = 0;
  double lap_s = 0.0;
  app.add_option("--scenario", scenario, "videography scenario (default: the paper's set-up)");
  app.add_option("--json", json_path, "also write the JSON object to FILE");
  app.add_option("--trials", trials, "flights (laps) to time")->check(CLI::Range(1, 100));
  app.add_option("--iterations", max_iterations, "MPC iteration budget per step (default: the library's)")
      ->check(CLI::Range(1, 1000));
  app.add_option("--lap-s", lap_s, "fly only the first S seconds of the lap (smoke runs)")->check(CLI::Range(1.0, 1e4));
  app.add_flag("--in-turn", in_turn, "fly the drones' control steps in turn on one thread (default: one thread each)");
  app.add_flag("--strict", strict,
               "fail unless solve wall median <= 10 ms, p90 <= 40 ms; CPU median <= 2 ms, p90 <= 4 ms, max <= 10 "
               "ms; no failure; flight >= 35x real time in CPU time and >= 25x on the wall clock");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  vg::VideographyScenario s;
  auto loaded = vg::LoadVideographyScenario(scenario, {});
  if (!loaded) {
    for (const auto& e : loaded.error().Lines()) std::cerr << "error: " << e << "\n";
    return 2;
  }
  s = std::move(loaded).value();
  vg::IlpOptions io;
  io.time_limit_s = s.planner.time_limit_s;
  auto planned = vg::PlanShots(s, io);
  if (!planned || planned->result.assignment.empty()) {
    std::cerr << "error: planning " << scenario << ": "
              << (planned ? std::string(vg::ToString(planned->result.status)) : planned.error().message) << "\n";
    return 2;
  }
  const vg::Plan plan = std::move(planned).value();
  vg::FlightParams fp;
  fp.mpc = s.mpc;
  if (max_iterations > 0) fp.mpc.max_iterations = max_iterations;
  if (lap_s > 0.0) fp.duration_s = std::min(lap_s, s.target.lap_s);
  fp.parallel_drones = !in_turn;
  const double flown_each_s = lap_s > 0.0 ? fp.duration_s : s.target.lap_s;
  std::vector<double> wall, cpu;
  int cuts = 0, failures = 0, solves = 0;
  double flight_wall = 0.0, flown_s = 0.0;
  const double load_before = Load1();
  const double cpu0 = ProcessCpuS();
  for (int k = 0; k < trials; ++k) {
    const auto flown = vg::FlyTrial(s, plan, fp, k, false);
    if (!flown) {
      std::cerr << "error: " << flown.error().message << "\n";
      return 1;
    }
    const vg::TrialResult& r = *flown;
    wall.insert(wall.end(), r.solve_ms.begin(), r.solve_ms.end());
    cpu.insert(cpu.end(), r.solve_cpu_ms.begin(), r.solve_cpu_ms.end());
    cuts += r.budget_cuts;
    failures += r.failures;
    solves += r.solves;
    flight_wall += r.wall_s;
    flown_s += flown_each_s;
  }
  const double flight_cpu = ProcessCpuS() - cpu0;
  const double load_after = Load1();
  const double speed = flown_s / std::max(1e-9, flight_wall);
  const double speed_cpu = flown_s / std::max(1e-9, flight_cpu);
  const auto over_budget = std::count_if(wall.begin(), wall.end(), [](double ms) { return ms > kPaperBudgetMs; });
  nlohmann::json j;
  j["scenario"] = s.name;
  j["horizon"] = fp.mpc.horizon;
  j["dt_s"] = fp.mpc.dt_s;
  j["unknowns"] = 6 * ((fp.mpc.horizon - 1 + fp.mpc.input_knot_steps - 1) / fp.mpc.input_knot_steps + 1);
  j["max_iterations"] = fp.mpc.max_iterations;
  j["drones"] = s.drones;
  j["solves"] = solves;
  j["solve_ms_median"] = Quantile(wall, 0.5);
  j["solve_ms_p90"] = Quantile(wall, 0.9);
  j["solve_ms_max"] = Quantile(wall, 1.0);
  j["solve_cpu_ms_median"] = Quantile(cpu, 0.5);
  j["solve_cpu_ms_p90"] = Quantile(cpu, 0.9);
  j["solve_cpu_ms_max"] = Quantile(cpu, 1.0);
  j["budget_cuts"] = cuts;
  j["failures"] = failures;
  j["flight_s"] = flown_s;
  j["flight_wall_s"] = flight_wall;
  j["flight_cpu_s"] = flight_cpu;
  j["speed_x_realtime"] = speed;
  j["speed_x_realtime_cpu"] = speed_cpu;
  j["parallel_drones"] = fp.parallel_drones;
  j["solves_over_paper_budget"] = over_budget;
  j["host_load_1min"] = {load_before, load_after};
  j["target_solve_ms_median"] = 10.0;
  j["target_speed_x_realtime"] = 50.0;
  j["paper_budget_ms"] = 40.0;
  std::cout << std::fixed << std::setprecision(2) << "MPC per step, N = " << fp.mpc.horizon << " x " << fp.mpc.dt_s
            << " s, " << j["unknowns"].get<int>() << " unknowns, budget " << fp.mpc.max_iterations << " iterations, "
            << solves << " solves (" << s.drones << " drones, " << trials << " x " << flown_each_s << " s)\n"
            << "                 median      p90      max\n"
            << "solve wall ms " << std::setw(9) << Quantile(wall, 0.5) << std::setw(9) << Quantile(wall, 0.9)
            << std::setw(9) << Quantile(wall, 1.0) << "   (target median <= 10 ms; paper: iterate cut at 40 ms)\n"
            << "solve CPU ms  " << std::setw(9) << Quantile(cpu, 0.5) << std::setw(9) << Quantile(cpu, 0.9)
            << std::setw(9) << Quantile(cpu, 1.0) << "\n"
            << "budget cuts   " << cuts << " of " << solves << " (iteration budget, iterate used), failures "
            << failures << ", over the paper's 40 ms: " << over_budget << "\n"
            << "flight        " << speed << "x real time on the wall clock, " << speed_cpu
            << "x in CPU time (target >= 50x; drones " << (fp.parallel_drones ? "on a thread each" : "in turn") << ")\n"
            << "host load     " << load_before << " -> " << load_after << " (1-minute average, "
            << std::thread::hardware_concurrency() << " cores)\n";
  std::cout << j.dump(2) << "\n";
  if (!json_path.empty()) std::ofstream(json_path) << j.dump(2) << "\n";
  if (speed < 50.0) std::cerr << "videography_mpc_bench: flight " << speed << "x real time, below the 50x target\n";
  if (!strict) return 0;
  bool ok = true;
  const auto check = [&](bool holds, const std::string& what) {
    if (!holds) std::cerr << "videography_mpc_bench --strict: " << what << "\n";
    ok = ok && holds;
  };
  check(Quantile(wall, 0.5) <= kMedianWallMs,
        "median wall solve " + std::to_string(Quantile(wall, 0.5)) + " ms > 10 ms");
  check(Quantile(wall, 0.9) <= kPaperBudgetMs, "p90 wall solve " + std::to_string(Quantile(wall, 0.9)) + " ms > 40 ms");
  check(Quantile(cpu, 0.5) <= kMedianCpuMs, "median CPU solve " + std::to_string(Quantile(cpu, 0.5)) + " ms > 2 ms");
  check(Quantile(cpu, 0.9) <= kP90CpuMs, "p90 CPU solve " + std::to_string(Quantile(cpu, 0.9)) + " ms > 4 ms");
  check(Quantile(cpu, 1.0) <= kMaxCpuMs, "max CPU solve " + std::to_string(Quantile(cpu, 1.0)) + " ms > 10 ms");
  check(failures == 0, std::to_string(failures) + " failed solves");
  check(speed_cpu >= kMinSpeedCpu, "flight " + std::to_string(speed_cpu) + "x real time in CPU time < 35x");
  check(speed >= kMinSpeedWall, "flight " + std::to_string(speed) + "x real time on the wall clock < 25x");
  return ok ? 0 : 1;
}
