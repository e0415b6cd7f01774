// swarmtrack simulate SCENARIO [--runs N] [--seed S] [--set key=value]... [--json FILE] [--plot DIR]

#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>
#include <sstream>

#include "commands.h"
#include "swarmtrack/recording/run_recorder.h"
#include "swarmtrack/report/plots.h"
#include "swarmtrack/report/progress.h"
#include "swarmtrack/report/report.h"
#include "swarmtrack/scenario/scenario.h"
#include "swarmtrack/sim/monte_carlo.h"
#include "swarmtrack/videography/scenario.h"

namespace swarmtrack::cli {

int RunSimulate(int argc, char** argv) {
  // A videography scenario (a `shots` array) is flown by its own loop (simulate_videography_command.cc).
  for (int i = 1; i < argc; ++i) {
    if (argv[i][0] != '-' && videography::IsVideographyScenarioFile(argv[i])) return RunSimulateVideography(argc, argv);
  }
  CLI::App app{"Run a scenario in one process: every vehicle has its own estimator and controller objects and "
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
  std::string record_path;
  std::string record_compression = "zstd";
  app.add_option("--record", record_path,
                 "write the first run as an MCAP file (Protobuf; Foxglove opens it): wire messages, 3D scene, "
                 "plots, log lines");
  app.add_option("--record-compression", record_compression, "chunk compression of --record: zstd, lz4 or none")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // --help is not an error; every bad argument exits 2
  }

  scenario::Scenario sc;
  std::vector<std::string> errors;
  if (!scenario::LoadScenarioWithSets(scenario_path, sets, &sc, &errors)) {
    for (const auto& e : errors) std::cerr << "error: " << e << "\n";
    return 2;
  }
  sim::BatchOptions options;
  options.runs = runs > 0 ? runs : sc.runs;
  options.seed = seed_given ? seed : sc.seed;
  options.first_run = first_run;
  report::ProgressBar bar("simulate " + sc.name, options.runs, !quiet);
  options.progress = [&bar](int done, int) { bar.Update(done); };
  recording::RunRecorder recorder;
  if (!record_path.empty()) {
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
    recording::WriterOptions wo;
    recording::ParseCompression(record_compression, &wo.compression);
    std::string why;
    if (!recorder.Open(record_path, sc, info, wo, &why)) {
      std::cerr << "swarmtrack simulate: --record: " << why << "\n";
      return 1;
    }
    options.first_run_observer = &recorder;
  }
  sim::Trace trace;
  sim::ErrorSeries series;
  const bool want_plots = !plot_dir.empty();
  const sim::BatchReport r = sim::RunBatch(sc, options, want_plots ? &trace : nullptr, want_plots ? &series : nullptr);
  bar.Finish();
  report::PrintTable(std::cout, r);
  if (!record_path.empty()) {
    std::string why;
    if (!recorder.Close(&why)) {
      std::cerr << "swarmtrack simulate: --record: " << why << "\n";
      return 1;
    }
    const recording::Statistics& st = recorder.statistics();
    std::cout << "recording           " << record_path << " (run " << options.first_run << ", " << st.message_count
              << " messages on " << st.channel_count << " channels, " << st.chunk_count << " chunks)\n";
  }
  if (!json_path.empty()) {
    std::string why;
    nlohmann::json j = report::ToJson(r);
    j["source"] = scenario_path;
    j["mode"] = "simulate";
    if (!report::WriteJsonFile(json_path, j, &why)) {
      std::cerr << "swarmtrack simulate: " << why << "\n";
      return 1;
    }
  }
  if (want_plots) {
    std::string why;
    std::vector<std::string> pngs;
    if (!report::WriteRunPlots(plot_dir, sc, trace, series, &pngs, &why)) {
      std::cerr << "swarmtrack simulate: plots: " << why << "\n";
      return 1;
    }
    for (const auto& p : pngs) std::cout << "plot                " << p << "\n";
  }
  return 0;
}

}  // namespace swarmtrack::cli
