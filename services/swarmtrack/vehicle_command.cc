// swarmtrack vehicle SCENARIO --id N [--dds ...] [--peers A,B,...] ...
// One vehicle's processes (sensing, estimator, control) on this host, under the supervisor: logs in
// the run directory, restart on crash with bounded exponential back-off, clean stop on
// SIGINT/SIGTERM, and none outlives this command. Hosts may come up in any order: a process that
// finds no world within --discovery-timeout exits and is started again.

#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "host_plan.h"
#include "swarmtrack/transport/transport.h"

namespace swarmtrack::cli {
int RunVehicle(int argc, char** argv) {
  CLI::App app{
      "Run one vehicle (its sensing, estimator and control processes) on this host, supervised: "
      "restarted on crash, stopped cleanly on SIGINT/SIGTERM. The world and the other vehicles run "
      "elsewhere (swarmtrack world, other hosts) on the same --domain and --prefix.",
      "swarmtrack vehicle"};
  HostOptions o;
  AddHostOptions(&app, &o);
  int id = -1;
  app.add_option("--id", id, "vehicle index (0-based, below the scenario's vehicle count)")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (id < 0 || id > 0xFFFF) {
    std::cerr << "swarmtrack vehicle: --id: expected 0..65535, got " << id << "\n";
    return 2;
  }
  if (!PrepareHost("vehicle", &o, {"swarmtrack-sensing", "swarmtrack-estimator", "swarmtrack-control"})) return 2;
  if (const std::string why = CheckHostSecurity(o, id); !why.empty()) {
    std::cerr << "swarmtrack vehicle: --security: " << why << "\n";
    return 2;
  }
  supervisor::Supervisor::InstallStopSignals();
  supervisor::Supervisor s(
      {.run_dir = o.run_dir, .log = &std::cerr, .log_name = "swarmtrack vehicle " + std::to_string(id)});
  std::string why;
  for (auto& c : VehicleProcesses(o, id)) {
    if (const core::Status added = s.Add(std::move(c)); !added.ok()) {
      std::cerr << "swarmtrack vehicle: " << added.error().message << "\n";
      return 2;
    }
  }
  if (const core::Status started = s.Start(); !started.ok()) {
    std::cerr << "swarmtrack vehicle: " << started.error().message << "\n";
    return 1;
  }
  std::cerr << "swarmtrack vehicle " << id << ": run directory " << o.run_dir << ", domain " << o.domain << ", "
            << o.discovery << " discovery\n";
  return s.Run().ExitCode();
}

}  // namespace swarmtrack::cli
