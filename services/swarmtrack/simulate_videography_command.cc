// swarmtrack simulate VIDEOGRAPHY_SCENARIO [--runs N] [--seed S] [--set key=value]... [--json FILE] [--plot DIR]
//                   [--record FILE.mcap] [--foxglove PORT [--foxglove-wait S]] [--pace X]
// The videography flight of Ray et al. (IROS 2021) in one process: plan-shots' assignment, then every
// drone's viewpoint MPC in closed loop, the car driving a fresh lap per run (§V's ten trials).

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "commands.h"
#include "live_view.h"
#include "run_sinks.h"
#include "swarmtrack/recording/mcap.h"
#include "swarmtrack/recording/videography_recorder.h"
#include "swarmtrack/report/plots.h"
#include "swarmtrack/report/progress.h"
#include "swarmtrack/report/report.h"
#include "swarmtrack/videography/flight.h"
#include "swarmtrack/videography/flight_steps.h"
#include "swarmtrack/videography/roadmap.h"
#include "swarmtrack/videography/scenario.h"
#include "swarmtrack/videography/wire.h"
#include "videography_report.h"

namespace swarmtrack::cli {

namespace {
namespace vg = videography;

const char* kTerminal = "set terminal pngcairo size 1200,900 enhanced font 'sans,10'\n";

// Fig. 6 with the flown paths of run 0: obstacles, the car's lap, each drone's path, dots in shots,
// and the reference paths between shots each drone was given (the PRM* paths FlyTrial plans, the
// ones of plan-shots --plot), so a detour can be told from a tracking error.
bool WriteFig6Flown(const std::string& dir, const vg::VideographyScenario& s, const vg::Plan& plan,
                    const vg::TrialResult& run, std::vector<std::string>* pngs, std::string* why) {
  auto built = vg::Roadmap::Build(s.obstacles, vg::RoadmapParamsOf(s));
  if (!built) return (*why = built.error().message, false);
  const std::unique_ptr<vg::Roadmap> map = std::move(built).value();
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
  // From index 3 + drones on: the reference paths between shots of each drone that has any (one
  // block per transition); gnuplot rejects an index without points, so a drone without is left out.
  std::vector<std::size_t> with_paths;
  for (std::size_t k = 0; k < run.trace.size(); ++k) {
    vg::DroneSchedule sched = vg::ScheduleOf(plan, static_cast<int>(k));
    if (const core::Status paths = vg::PlanTransitions(*map, &sched); !paths.ok())
      return (*why = paths.error().message, false);
    bool any = false;
    for (std::size_t i = 1; i < sched.shots.size(); ++i) any = any || !sched.shots[i].approach.empty();
    if (!any) continue;
    with_paths.push_back(k);
    for (std::size_t i = 1; i < sched.shots.size(); ++i) {
      for (const Vec3& p : sched.shots[i].approach) d << p.x() << " " << p.y() << "\n";
      d << "\n";
    }
    d << "\n";
  }
  d.close();
  if (!d) {
    *why = "cannot write " + dir + "/fig6_flown.dat";
    return false;
  }
  std::ofstream g(dir + "/fig6_flown.gp");
  g << kTerminal << "set output 'fig6_flown.png'\n"
    << "set title 'Fig. 6: obstacles, mean car path (colour: speed, m/s), the car this run (grey), drones (dots: "
       "filming; dashed: their PRM reference paths between shots)'\nset xlabel 'x (m)'\nset ylabel 'y (m)'\nset size ratio -1\nset grid\nset key below\n"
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
  for (std::size_t i = 0; i < with_paths.size(); ++i) {
    const std::size_t k = with_paths[i];
    g << ", '' index " << 3 + run.trace.size() + i << " with lines lw 1.5 dt 2 lc rgb '" << colours[k % 6]
      << "' title 'drone " << k + 1 << " reference paths between shots (PRM)'";
  }
  g << "\n";
  g.close();
  if (const core::Status drawn = report::RunGnuplot(dir + "/fig6_flown.gp"); !drawn.ok())
    return (*why = drawn.error().message, false);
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
  RunSinkOptions sink_options;
  AddRunSinkOptions(app, &sink_options,
                    "record run 1 as an MCAP file (the videography wire messages, 3D scene, plots, log; Foxglove "
                    "opens it; swarmtrack report recomputes the report from it)",
                    "run 1 at this multiple of real time (1: real time; 0: as fast as it computes); default 1 with "
                    "--foxglove, else 0");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (seed >= 0) sets.push_back("seed=" + std::to_string(seed));
  vg::VideographyScenario sc;
  auto loaded = vg::LoadVideographyScenario(scenario_path, sets);
  if (!loaded) {
    for (const auto& e : loaded.error().Lines()) std::cerr << "error: " << e << "\n";
    return 2;
  }
  sc = std::move(loaded).value();
  vg::IlpOptions options;
  options.time_limit_s = sc.planner.time_limit_s;
  auto planned = vg::PlanShots(sc, options);
  if (!planned) {
    std::cerr << "error: " << scenario_path << ": " << planned.error().message << "\n";
    return 2;
  }
  const vg::Plan plan = std::move(planned).value();
  std::string why;
  if (plan.result.assignment.empty()) {
    std::cerr << "swarmtrack simulate: no shot assignment to fly (" << vg::ToString(plan.result.status) << ")"
              << (plan.result.diagnosis.empty() ? "" : ": " + plan.result.diagnosis) << "\n";
    return 3;
  }
  vg::FlightParams fp;
  fp.mpc = sc.mpc;
  fp.duration_s = duration_s;
  const bool want_plots = !plot_dir.empty() || !trace_path.empty();
  // --record / --foxglove: run 1 as the messages the distributed services would exchange (the
  // same encoders), into a file, a live view or both (the same channels).
  recording::VideographyRecorder recorder;
  RunSinks sinks;
  const bool recording = sink_options.any();
  const double pace = sink_options.Pace();
  const std::string& record_path = sink_options.record_path;
  if (recording) {
    recording::VideographyRunInfo info;
    info.command = "simulate";
    info.scenario_path = scenario_path;
    std::ifstream in(scenario_path);
    std::stringstream text;
    text << in.rdbuf();
    info.scenario_toml = text.str();
    info.sets = sets;
    info.trial = 0;
    info.duration_s = duration_s;
    if (!OpenRunSinks("simulate", sink_options, &sinks)) return 1;
    if (const core::Status opened = recorder.Open(sinks.sink, sc, info); !opened.ok()) {
      std::cerr << "swarmtrack simulate: --record: " << opened.error().message << "\n";
      return 1;
    }
    const auto assignment = vg::EncodeAssignment(plan, sc.drones, sc.shots.size(), 1);
    if (!assignment) {
      std::cerr << "swarmtrack simulate: --record: the assignment: " << assignment.error().message << "\n";
      return 1;
    }
    recorder.PutAssignment(*assignment, 0, {});
    if (sinks.server) WaitForLiveViewer("simulate", sink_options.live_view, *sinks.server);
  }
  std::vector<vg::TrialResult> results;
  report::ProgressBar bar("simulate " + sc.name, runs, !quiet);
  for (int k = 0; k < runs; ++k) {
    vg::FlightParams run_params = fp;
    const auto wall0 = CliClock().Now();
    if (k == 0 && (recording || pace > 0.0)) {
      run_params.on_step = [&](const vg::FlightStepView& v) {
        if (recording) recorder.PutFlightStep(v);
        if (pace > 0.0) {
          CliClock().SleepUntil(
              wall0 + std::chrono::duration_cast<core::Duration>(std::chrono::duration<double>(v.t_s / pace)));
        }
      };
    }
    auto flown = vg::FlyTrial(sc, plan, run_params, k, want_plots);
    if (!flown) {
      std::cerr << "swarmtrack simulate: " << flown.error().message << "\n";
      return 2;
    }
    results.push_back(std::move(flown).value());
    bar.Update(k + 1);
  }
  bar.Finish();

  const double flown_s = duration_s > 0.0 ? std::min(duration_s, sc.target.lap_s) : sc.target.lap_s;
  std::ostringstream plan_line;
  plan_line << vg::ToString(plan.result.status) << ", objective " << plan.result.objective;
  nlohmann::json j = VideographyReport(sc, scenario_path, plan_line.str(), results, flown_s, std::cout);
  if (recording) {
    recorder.EndRun(results.front().wall_s, "");
    if (const core::Status closed = recorder.Close(); !closed.ok()) {
      std::cerr << "swarmtrack simulate: --record: " << closed.error().message << "\n";
      return 1;
    }
    if (sinks.server) PrintLiveViewStats(std::cout, *sinks.server);
    if (sinks.file) {
      const recording::Statistics& st = sinks.file->statistics();
      std::cout << "recording           " << record_path << " (run 1, " << recorder.steps_written() << " steps, "
                << st.message_count << " messages on " << st.channel_count << " channels, " << st.chunk_count
                << " chunks)\n";
    }
  }
  if (!trace_path.empty()) {
    std::ofstream f(trace_path);
    f << vg::TraceCsv(results.front());
    if (!f) {
      std::cerr << "swarmtrack simulate: cannot write " << trace_path << "\n";
      return 1;
    }
  }
  if (!json_path.empty()) {
    if (const core::Status written = report::WriteJsonFile(json_path, j); !written.ok()) {
      std::cerr << "swarmtrack simulate: " << written.error().message << "\n";
      return 1;
    }
  }
  if (!plot_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(plot_dir, ec);
    std::vector<std::string> pngs;
    if (const core::Status drawn = WriteVideographyFig5(plot_dir, sc, results, &pngs); !drawn.ok()) {
      std::cerr << "swarmtrack simulate: plots: " << drawn.error().message << "\n";
      return 1;
    }
    if (!WriteFig6Flown(plot_dir, sc, plan, results.front(), &pngs, &why)) {
      std::cerr << "swarmtrack simulate: plots: " << why << "\n";
      return 1;
    }
    for (const auto& p : pngs) std::cout << "plot                " << p << "\n";
  }
  return 0;
}

}  // namespace swarmtrack::cli
