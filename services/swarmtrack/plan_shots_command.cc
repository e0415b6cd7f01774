// swarmtrack plan-shots SCENARIO [--set key=value]... [--json FILE] [--plot DIR] [--lp FILE]
// The high-level shot planner of Ray et al. (IROS 2021), Algorithm 1, on a videography scenario.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "swarmtrack/report/plots.h"
#include "swarmtrack/report/report.h"
#include "swarmtrack/videography/flight_steps.h"
#include "swarmtrack/videography/scenario.h"

namespace swarmtrack::cli {

namespace {
namespace vg = videography;

const char* kTerminal = "set terminal pngcairo size 1000,700 enhanced font 'sans,11'\n";

// Fig. 4: H_shot(t) of every shot, one panel per drone with the shots assigned to it (one panel
// with every shot when there is no assignment); the chosen start marked.
bool WriteFig4(const std::string& dir, const vg::VideographyScenario& s, const vg::Plan& plan, std::string* png,
               std::string* why) {
  const std::string dat = dir + "/fig4_shot_cost.dat", gp = dir + "/fig4_shot_cost.gp";
  std::ofstream d(dat);
  for (std::size_t j = 0; j < plan.heuristics.size(); ++j) {
    d << "# shot " << j + 1 << "\n";
    for (std::size_t i = 0; i < plan.heuristics[j].start_s.size(); ++i)
      d << plan.heuristics[j].start_s[i] << " " << plan.heuristics[j].h_shot[i] << "\n";
    d << "\n\n";
  }
  // The chosen starts: one block per shot after the curves.
  std::vector<int> drone_of(s.shots.size(), -1);
  for (std::size_t j = 0; j < s.shots.size(); ++j) {
    d << "# chosen " << j + 1 << "\n";
    for (const vg::AssignedShot& a : plan.result.assignment) {
      if (a.shot == j) {
        d << a.start_s << " " << a.shot_cost << "\n";
        drone_of[j] = a.drone;
      }
    }
    d << "\n\n";
  }
  d.close();  // gnuplot reads it next
  if (!d) {
    *why = "cannot write " + dat;
    return false;
  }
  const bool assigned = !plan.result.assignment.empty();
  const int panels = assigned ? s.drones : 1;
  std::ofstream g(gp);
  g << kTerminal << "set output 'fig4_shot_cost.png'\n"
    << "set multiplot layout " << panels
    << ",1 title 'Fig. 4: expected H_{shot}(t) of the heuristic path, chosen starts marked'\n"
    << "set xlabel 't (s)'\nset ylabel 'H_{shot}'\nset key outside right\nset grid\nset xrange [0:" << s.target.lap_s
    << "]\n";
  const std::size_t n = s.shots.size();
  for (int panel = 0; panel < panels; ++panel) {
    g << "set title '" << (assigned ? "drone " + std::to_string(panel + 1) : std::string("all shots (no assignment)"))
      << "'\n";
    std::string cmd;
    for (std::size_t j = 0; j < n; ++j) {
      if (assigned && drone_of[j] != panel) continue;
      cmd += std::string(cmd.empty() ? "plot " : ", ") + "'fig4_shot_cost.dat' index " + std::to_string(j) +
             " with lines lw 2 lc " + std::to_string(j + 1) + " title 'shot " + std::to_string(j + 1) + "'";
      if (assigned) {
        cmd +=
            ", '' index " + std::to_string(n + j) + " with points pt 7 ps 2 lc " + std::to_string(j + 1) + " notitle";
      }
    }
    g << (cmd.empty() ? "plot 0 notitle" : cmd) << "\n";
  }
  g << "unset multiplot\n";
  g.close();
  *png = dir + "/fig4_shot_cost.png";
  if (const core::Status drawn = report::RunGnuplot(gp); !drawn.ok()) return (*why = drawn.error().message, false);
  return true;
}

// Fig. 6 (top view): obstacles (horizontal section through the centre), warm-up laps, the mean path
// coloured by speed, and each drone's reference: x̃ during its shots (thick) and straight
// transitions between them (dashed: the PRM reference paths are not built yet).
bool WriteFig6(const std::string& dir, const vg::VideographyScenario& s, const vg::Plan& plan, std::string* png,
               std::string* why) {
  const std::string dat = dir + "/fig6_paths.dat", gp = dir + "/fig6_paths.gp";
  auto built = vg::Roadmap::Build(s.obstacles, vg::RoadmapParamsOf(s));
  if (!built) return (*why = built.error().message, false);
  const std::unique_ptr<vg::Roadmap> map = std::move(built).value();
  std::ofstream d(dat);
  d << "# obstacles\n";
  for (const vg::Ellipsoid& o : s.obstacles) {
    for (int k = 0; k <= 72; ++k) {
      const double a = 2 * kPi * k / 72;
      const Vec3 p = o.centre + o.rotation * Vec3(o.semi_axes.x() * std::cos(a), o.semi_axes.y() * std::sin(a), 0);
      d << p.x() << " " << p.y() << "\n";
    }
    d << "\n";
  }
  d << "\n# warm-up laps\n";
  for (const vg::Trajectory& t : plan.warmup) {
    for (const Vec2& p : t.xy) d << p.x() << " " << p.y() << "\n";
    d << "\n";
  }
  d << "\n# mean path: x y speed\n";
  for (std::size_t k = 0; k < plan.mean.size(); ++k)
    d << plan.mean.xy[k].x() << " " << plan.mean.xy[k].y() << " " << plan.mean.Speed(k) << "\n";
  d << "\n\n";
  for (int drone = 0; drone < s.drones; ++drone) {
    d << "# drone " << drone + 1 << " shots\n";
    std::vector<const vg::AssignedShot*> mine;
    for (const vg::AssignedShot& a : plan.result.assignment) {
      if (a.drone == drone) mine.push_back(&a);
    }
    for (const vg::AssignedShot* a : mine) {
      const vg::ShotHeuristic& h = plan.heuristics[a->shot];
      const auto k0 = static_cast<std::size_t>(std::lround(a->start_s / s.target.dt_s));
      for (std::size_t k = k0; k <= k0 + h.duration_steps; ++k)
        d << h.reference[k].x() << " " << h.reference[k].y() << "\n";
      d << "\n";
    }
    // The reference paths between shots the drone flies (the PRM* paths of FlyTrial).
    d << "\n# drone " << drone + 1 << " transitions (PRM reference paths)\n";
    vg::DroneSchedule sched = vg::ScheduleOf(plan, drone);
    if (const core::Status paths = vg::PlanTransitions(*map, &sched); !paths.ok())
      return (*why = paths.error().message, false);
    for (std::size_t i = 1; i < sched.shots.size(); ++i) {
      for (const Vec3& p : sched.shots[i].approach) d << p.x() << " " << p.y() << "\n";
      d << "\n";
    }
    d << "\n";
  }
  d.close();  // gnuplot reads it next
  if (!d) {
    *why = "cannot write " + dat;
    return false;
  }
  std::ofstream g(gp);
  g << kTerminal << "set output 'fig6_paths.png'\n"
    << "set title 'Fig. 6: obstacles, warm-up laps, mean path (colour: speed, m/s), reference per drone (top view)'\n"
    << "set xlabel 'x (m)'\nset ylabel 'y (m)'\nset size ratio -1\nset grid\nset key below\n"
    << "set palette rgb 33,13,10\nset cblabel 'car speed (m/s)'\n"
    << "plot 'fig6_paths.dat' index 0 with lines lw 3 lc rgb '#3050c0' title 'obstacles', "
    << "'' index 1 with lines lw 1 lc rgb '#b0b0b0' title 'warm-up laps', "
    << "'' index 2 using 1:2:3 with lines lw 4 palette title 'mean path'";
  const char* colours[] = {"#d02020", "#2060e0", "#20a040", "#a020c0", "#e08000", "#008080"};
  for (int drone = 0; drone < s.drones; ++drone) {
    const std::string c = colours[drone % 6];
    g << ", '' index " << 3 + 2 * drone << " with linespoints lw 3 pt 7 ps 0.5 lc rgb '" << c << "' title 'drone "
      << drone + 1 << " shots'"
      << ", '' index " << 4 + 2 * drone << " with lines lw 1.5 lc rgb '" << c << "' title 'drone " << drone + 1
      << " reference paths between shots'";
  }
  g << "\n";
  g.close();
  *png = dir + "/fig6_paths.png";
  if (const core::Status drawn = report::RunGnuplot(gp); !drawn.ok()) return (*why = drawn.error().message, false);
  return true;
}
}  // namespace

int RunPlanShots(int argc, char** argv) {
  CLI::App app{
      "Plan which drone films which shot when (Ray et al. 2021, Algorithm 1): warm-up laps, the target's "
      "trajectory distribution, the shot heuristic, importance-sampled start times and the ILP (6) on CBC.",
      "swarmtrack plan-shots"};
  std::string scenario_path, json_path, plot_dir, lp_path;
  std::vector<std::string> sets;
  app.add_option("scenario", scenario_path, "videography scenario file (TOML, scenarios/videography/)")->required();
  app.add_option("--set", sets, "override a scenario field, e.g. --set drones=1 --set shots[2].tau_s=5");
  app.add_option("--json", json_path, "write the plan as one JSON object to FILE");
  app.add_option("--plot", plot_dir, "draw Fig. 4 (H_shot over time) and Fig. 6 (paths) into DIR (gnuplot, PNG)");
  app.add_option("--lp", lp_path, "also write the ILP instance as an LP file (CPLEX LP format) to FILE");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  vg::VideographyScenario sc;
  auto loaded = vg::LoadVideographyScenario(scenario_path, sets);
  if (!loaded) {
    for (const auto& e : loaded.error().Lines()) std::cerr << "error: " << e << "\n";
    return 2;
  }
  sc = std::move(loaded).value();
  vg::IlpOptions options;
  options.time_limit_s = sc.planner.time_limit_s;
  options.lp_path = lp_path;
  auto planned = vg::PlanShots(sc, options);
  if (!planned) {
    std::cerr << "error: " << scenario_path << ": " << planned.error().message << "\n";
    return 2;
  }
  const vg::Plan plan = std::move(planned).value();
  std::string why;
  const vg::AssignmentResult& r = plan.result;
  std::cout << "scenario            " << sc.name << " (" << sc.drones << " drones, " << sc.shots.size() << " shots, "
            << sc.planner.samples_per_shot << " starts sampled per shot)\n"
            << "heuristic           " << std::fixed << std::setprecision(3) << plan.heuristic_time_s << " s ("
            << plan.warmup.size() << " warm-up laps, " << plan.samples.size() << " sampled trajectories)\n"
            << "ILP                 " << r.variables << " variables, " << r.constraints << " constraints\n"
            << "status              " << vg::ToString(r.status) << "\n"
            << "solve time          " << r.solve_time_s << " s\n";
  if (!r.diagnosis.empty()) std::cout << "why                 " << r.diagnosis << "\n";
  if (!r.assignment.empty()) {
    std::cout << "objective           " << r.objective << " (best bound " << r.best_bound << ")\n\n"
              << " drone  shot  start_s   end_s   H_shot  H_trans\n";
    for (const vg::AssignedShot& a : r.assignment) {
      std::cout << std::setw(6) << a.drone + 1 << std::setw(6) << a.shot + 1 << std::setw(9) << std::setprecision(1)
                << a.start_s << std::setw(8) << a.end_s << std::setw(9) << std::setprecision(3) << a.shot_cost
                << std::setw(9) << a.transition_cost << "\n";
    }
  }
  if (!lp_path.empty()) std::cout << "lp                  " << lp_path << "\n";
  if (!json_path.empty()) {
    nlohmann::json j;
    j["scenario"] = sc.name;
    j["drones"] = sc.drones;
    j["shots"] = sc.shots.size();
    j["assignment"] = nlohmann::json::array();
    for (const vg::AssignedShot& a : r.assignment) {
      // drone and shot numbered from 1 as printed; cost = H_shot + H_trans (the edge cost, eqs. 4-5).
      j["assignment"].push_back({{"drone", a.drone + 1},
                                 {"shot", a.shot + 1},
                                 {"start_s", a.start_s},
                                 {"end_s", a.end_s},
                                 {"cost", a.shot_cost + a.transition_cost}});
    }
    j["objective"] = r.assignment.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.objective);
    j["status"] = vg::ToString(r.status);
    j["ilp_variables"] = r.variables;
    j["ilp_constraints"] = r.constraints;
    j["solve_time_s"] = r.solve_time_s;
    if (const core::Status written = report::WriteJsonFile(json_path, j); !written.ok()) {
      std::cerr << "swarmtrack plan-shots: " << written.error().message << "\n";
      return 1;
    }
  }
  if (!plot_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(plot_dir, ec);
    std::string png4, png6;
    if (!WriteFig4(plot_dir, sc, plan, &png4, &why) || !WriteFig6(plot_dir, sc, plan, &png6, &why)) {
      std::cerr << "swarmtrack plan-shots: plots: " << why << "\n";
      return 1;
    }
    std::cout << "plot                " << png4 << "\nplot                " << png6 << "\n";
  }
  return r.assignment.empty() ? 3 : 0;
}

}  // namespace swarmtrack::cli
