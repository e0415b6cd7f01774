// swarmtrack simulate SCENARIO [--runs N] [--seed S] [--set key=value]... [--json FILE] [--plot DIR]
//                   [--record FILE.mcap] [--foxglove PORT [--foxglove-address A] [--foxglove-wait S]] [--pace X]

#include <CLI/CLI.hpp>
#include <chrono>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>

#include "commands.h"
#include "live_view.h"
#include "run_sinks.h"
#include "swarmtrack/recording/run_recorder.h"
#include "swarmtrack/report/plots.h"
#include "swarmtrack/report/progress.h"
#include "swarmtrack/report/report.h"
#include "swarmtrack/scenario/scenario.h"
#include "swarmtrack/sim/monte_carlo.h"
#include "swarmtrack/videography/scenario.h"

namespace swarmtrack::cli {
namespace {

/// Forwards every call to `inner` (if not null) and holds each step back until the wall clock reaches its
/// simulation time divided by `pace` (1: real time), so a live viewer sees the swarm fly at the
/// speed it would. A step that runs late is not made up for by skipping: the run just lags.
class PacedObserver final : public sim::StepObserver {
 public:
  PacedObserver(sim::StepObserver* inner, double pace) : inner_(inner), pace_(pace) {}
  void OnStepBegin(std::uint64_t step, double time_s, const target::TargetState& target,
                   const std::vector<sim::VehicleTruthView>& vehicles) override {
    const auto now = CliClock().Now();
    if (!started_) {
      started_ = true;
      t0_ = now;
      time0_s_ = time_s;
    } else if (pace_ > 0.0) {
      CliClock().SleepUntil(
          t0_ + std::chrono::duration_cast<core::Duration>(std::chrono::duration<double>((time_s - time0_s_) / pace_)));
    }
    if (inner_ != nullptr) inner_->OnStepBegin(step, time_s, target, vehicles);
  }
  void OnObservation(VehicleId id, const sensing::SensorReading& r) override {
    if (inner_ != nullptr) inner_->OnObservation(id, r);
  }
  void OnVehicleState(const protocol::VehicleStatePacket& p) override {
    if (inner_ != nullptr) inner_->OnVehicleState(p);
  }
  void OnConsensus(const protocol::ConsensusPacket& p) override {
    if (inner_ != nullptr) inner_->OnConsensus(p);
  }
  void OnDelivered(sim::Channel c, VehicleId from, VehicleId to) override {
    if (inner_ != nullptr) inner_->OnDelivered(c, from, to);
  }
  void OnEstimate(VehicleId id, const estimation::TargetEstimate& e) override {
    if (inner_ != nullptr) inner_->OnEstimate(id, e);
  }
  void OnSetpoint(VehicleId id, const control::Setpoint& s) override {
    if (inner_ != nullptr) inner_->OnSetpoint(id, s);
  }
  void OnStepEnd(std::uint64_t step) override {
    if (inner_ != nullptr) inner_->OnStepEnd(step);
  }
  void OnRunEnd(const sim::Simulation& simulation) override {
    if (inner_ != nullptr) inner_->OnRunEnd(simulation);
  }

 private:
  sim::StepObserver* inner_;
  double pace_;
  bool started_ = false;
  core::TimePoint t0_;
  double time0_s_ = 0.0;
};

}  // namespace

int RunSimulate(int argc, char** argv) {
  // A videography scenario (a `shots` array) is flown by its own loop (simulate_videography_command.cc).
  for (int i = 1; i < argc; ++i) {
    if (argv[i][0] != '-' && videography::IsVideographyScenarioFile(argv[i])) return RunSimulateVideography(argc, argv);
  }
  CLI::App app{
      "Run a scenario in one process: every vehicle has its own estimator and controller objects and "
      "they talk only through a simulated radio.",
      "swarmtrack simulate"};
  std::string scenario_path;
  int runs = 0;
  std::uint64_t seed = 0;
  bool seed_given = false;
  std::vector<std::string> sets;
  std::string json_path;
  std::string plot_dir;
  bool quiet = false;
  app.add_option("scenario", scenario_path, "scenario file (TOML)")->required();
  app.add_option("--runs", runs, "Monte-Carlo runs (default: the scenario's)")->check(CLI::Range(1, 100000));
  // Read as text: CLI11 converts "-5" to an unsigned 18446744073709551611 without a word.
  app.add_option("--seed", seed, "root seed, 0..2^64-1 (default: the scenario's)")
      ->check([](const std::string& v) {
        return !v.empty() && v.find_first_not_of("0123456789") == std::string::npos && v.size() <= 20 &&
                       (v.size() < 20 || v <= "18446744073709551615")
                   ? std::string()
                   : "expected a whole number in [0, 18446744073709551615], got '" + v + "'";
      })
      ->each([&](const std::string&) { seed_given = true; });
  app.add_option("--set", sets, "override a scenario field, e.g. --set vehicles=12 --set target.speed=8");
  app.add_option("--json", json_path, "write the report as one JSON object to FILE");
  app.add_option("--plot", plot_dir, "draw the figures of run 0 into DIR (gnuplot, PNG)");
  int first_run = 0;
  app.add_option("--first-run", first_run, "index of the first run (replays run K of a batch alone)")
      ->check(CLI::Range(0, 1000000));
  app.add_flag("--quiet", quiet, "no progress bar");
  RunSinkOptions sink_options;
  AddRunSinkOptions(app, &sink_options,
                    "write the first run as an MCAP file (Protobuf; Foxglove opens it): wire messages, 3D scene, "
                    "plots, log lines",
                    "run the first run at X times real time (1: real time; 0: as fast as it computes); default 1 "
                    "with --foxglove, else 0");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // --help is not an error; every bad argument exits 2
  }

  scenario::Scenario sc;
  auto loaded = scenario::LoadScenarioWithSets(scenario_path, sets);
  if (!loaded) {
    for (const auto& e : loaded.error().Lines()) std::cerr << "error: " << e << "\n";
    return 2;
  }
  sc = std::move(loaded).value();
  sim::BatchOptions options;
  options.runs = runs > 0 ? runs : sc.runs;
  options.seed = seed_given ? seed : sc.seed;
  options.first_run = first_run;
  report::ProgressBar bar("simulate " + sc.name, options.runs, !quiet);
  options.progress = [&bar](int done, int) { bar.Update(done); };
  recording::RunRecorder recorder;
  RunSinks sinks;
  std::unique_ptr<PacedObserver> paced;
  const double pace = sink_options.Pace();
  const std::string& record_path = sink_options.record_path;
  if (sink_options.any()) {
    std::ifstream in(scenario_path);
    std::ostringstream text;
    text << in.rdbuf();
    recording::RunInfo info;
    info.scenario_path = scenario_path;
    info.scenario_toml = text.str();
    info.sets = sets;
    info.seed = options.seed;
    info.run_index = options.first_run;
    info.command = "simulate";
    if (!OpenRunSinks("simulate", sink_options, &sinks)) return 1;
    if (const core::Status opened = recorder.Open(sinks.sink, sc, info); !opened.ok()) {
      std::cerr << "swarmtrack simulate: --record: " << opened.error().message << "\n";
      return 1;
    }
    options.first_run_observer = &recorder;
    if (sinks.server) WaitForLiveViewer("simulate", sink_options.live_view, *sinks.server);
  }
  if (pace > 0.0) {
    // Pacing needs an observer even without a recording; it forwards to the recorder if there is one.
    paced = std::make_unique<PacedObserver>(options.first_run_observer, pace);
    options.first_run_observer = paced.get();
  }
  sim::Trace trace;
  sim::ErrorSeries series;
  const bool want_plots = !plot_dir.empty();
  const sim::BatchReport r = sim::RunBatch(sc, options, want_plots ? &trace : nullptr, want_plots ? &series : nullptr);
  bar.Finish();
  report::PrintTable(std::cout, r);
  if (!record_path.empty() || sinks.server) {
    std::string why;
    if (const core::Status closed = recorder.Close(); !closed.ok()) {
      std::cerr << "swarmtrack simulate: --record: " << closed.error().message << "\n";
      return 1;
    }
  }
  if (sinks.server) PrintLiveViewStats(std::cout, *sinks.server);
  if (!record_path.empty()) {
    const recording::Statistics& st = sinks.file->statistics();
    std::cout << "recording           " << record_path << " (run " << options.first_run << ", " << st.message_count
              << " messages on " << st.channel_count << " channels, " << st.chunk_count << " chunks)\n";
  }
  if (!json_path.empty()) {
    std::string why;
    nlohmann::json j = report::ToJson(r);
    j["source"] = scenario_path;
    j["mode"] = "simulate";
    if (const core::Status written = report::WriteJsonFile(json_path, j); !written.ok()) {
      std::cerr << "swarmtrack simulate: " << written.error().message << "\n";
      return 1;
    }
  }
  if (want_plots) {
    std::string why;
    std::vector<std::string> pngs;
    if (const core::Status drawn = report::WriteRunPlots(plot_dir, sc, trace, series, &pngs); !drawn.ok()) {
      std::cerr << "swarmtrack simulate: plots: " << drawn.error().message << "\n";
      return 1;
    }
    for (const auto& p : pngs) std::cout << "plot                " << p << "\n";
  }
  return 0;
}

}  // namespace swarmtrack::cli
