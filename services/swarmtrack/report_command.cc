// swarmtrack report FILE.mcap [--json F] [--plot DIR]: the run report recomputed from a recording.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <iostream>

#include "commands.h"
#include "swarmtrack/recording/mcap.h"
#include "swarmtrack/recording/run_report.h"
#include "swarmtrack/recording/videography_recorder.h"
#include "swarmtrack/report/plots.h"
#include "swarmtrack/report/report.h"
#include "videography_report.h"

namespace swarmtrack::cli {

int RunReport(int argc, char** argv) {
  CLI::App app{
      "Recompute the run report (the same JSON keys as simulate) from a recording made with "
      "'swarmtrack simulate --record', 'launch --record' or 'record', from the file alone (bearing-only and "
      "videography runs).",
      "swarmtrack report"};
  std::string path;
  std::string json_path;
  std::string plot_dir;
  app.add_option("recording", path, "MCAP file")->required();
  app.add_option("--json", json_path, "write the report as one JSON object to FILE");
  app.add_option("--plot", plot_dir, "draw the run's figures into DIR (gnuplot, PNG)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  recording::McapReader reader;
  if (const core::Status opened = reader.Open(path); !opened.ok()) {
    std::cerr << "swarmtrack report: " << opened.error().message << "\n";
    return 1;
  }
  if (!reader.info().complete) {
    std::cerr << "swarmtrack report: warning: " << path << ": " << reader.info().incomplete_reason << "\n";
  }
  if (recording::IsVideographyRecording(reader)) {
    // A videography flight (simulate --record, launch --record): simulate's report of one run.
    auto recorded = recording::VideographyReportFromRecording(reader);
    if (!recorded) {
      std::cerr << "swarmtrack report: " << path << ": " << recorded.error().message << "\n";
      return 1;
    }
    const recording::VideographyRecordedRun& run = *recorded;
    const double lap = run.scenario.target.lap_s;
    const double flown_s = run.duration_s > 0.0 ? std::min(run.duration_s, lap) : lap;
    nlohmann::json j = VideographyReport(run.scenario, run.scenario_path,
                                         "recorded by swarmtrack " + run.command + " (trial " +
                                             std::to_string(run.trial) + ", " + std::to_string(run.steps) + " steps)",
                                         {run.result}, flown_s, std::cout);
    j["recording"] = path;
    j["recorded_by"] = run.command;
    j["trial"] = run.trial;
    if (!json_path.empty()) {
      if (const core::Status written = report::WriteJsonFile(json_path, j); !written.ok()) {
        std::cerr << "swarmtrack report: " << written.error().message << "\n";
        return 1;
      }
    }
    if (!plot_dir.empty()) {
      // Fig. 5 (viewpoint against the shots' references); Fig. 6 needs the planner's mean path,
      // which is not in the recording.
      std::error_code ec;
      std::filesystem::create_directories(plot_dir, ec);
      std::vector<std::string> pngs;
      if (const core::Status drawn = WriteVideographyFig5(plot_dir, run.scenario, {run.result}, &pngs); !drawn.ok()) {
        std::cerr << "swarmtrack report: plots: " << drawn.error().message << "\n";
        return 1;
      }
      for (const auto& p : pngs) std::cout << "plot                " << p << "\n";
    }
    return 0;
  }
  auto recorded = recording::ReportFromRecording(reader);
  if (!recorded) {
    std::cerr << "swarmtrack report: " << path << ": " << recorded.error().message << "\n";
    return 1;
  }
  const recording::RecordedRun& run = *recorded;
  report::PrintTable(std::cout, run.report);
  if (!json_path.empty()) {
    nlohmann::json j = report::ToJson(run.report);
    j["source"] = run.scenario_path;
    j["mode"] = "simulate";
    j["recording"] = path;
    if (const core::Status written = report::WriteJsonFile(json_path, j); !written.ok()) {
      std::cerr << "swarmtrack report: " << written.error().message << "\n";
      return 1;
    }
  }
  if (!plot_dir.empty()) {
    std::vector<std::string> pngs;
    if (const core::Status drawn = report::WriteRunPlots(plot_dir, run.scenario, run.trace, run.errors, &pngs);
        !drawn.ok()) {
      std::cerr << "swarmtrack report: plots: " << drawn.error().message << "\n";
      return 1;
    }
    for (const auto& p : pngs) std::cout << "plot                " << p << "\n";
  }
  return 0;
}

}  // namespace swarmtrack::cli
