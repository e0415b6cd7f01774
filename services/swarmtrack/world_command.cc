// swarmtrack world SCENARIO [--serve-discovery A.B.C.D:PORT] ...
// The world alone on this host (physics, ground truth, the lockstep clock), supervised, plus
// optionally a Fast DDS discovery server for the swarm. Ends when the run ends.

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

int RunWorld(int argc, char** argv) {
  CLI::App app{
      "Run the world (simulated physics, ground truth and the lockstep clock) on this host, supervised. "
      "The vehicles run elsewhere (swarmtrack vehicle) on the same --domain and --prefix. Ends when the "
      "run ends; the result is in RUN_DIR/result.json.",
      "swarmtrack world"};
  HostOptions o;
  o.restart = "never";  // a restarted world would start the run again from step 0
  AddHostOptions(&app, &o);
  app.add_option("--radio-control", o.radio_control,
                 "with --radio-range network: Unix socket of the range controller that applies each step's "
                 "reachability to the network before the step (swarmtrack netlab sets it)");
  std::string serve;
  app.add_option("--serve-discovery", serve,
                 "also run a Fast DDS discovery server on this host at A.B.C.D:PORT (for hosts with "
                 "--discovery server --discovery-server A.B.C.D:PORT)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (!serve.empty()) {
    if (const auto address = transport::ParseUdpAddress(serve); !address) {
      std::cerr << "swarmtrack world: --serve-discovery: " << address.error().message << "\n";
      return 2;
    }
  }
  if (!PrepareHost("world", &o, {"swarmtrack-world"})) return 2;
  if (const std::string why = CheckHostSecurity(o, -1); !why.empty()) {
    std::cerr << "swarmtrack world: --security: " << why << "\n";
    return 2;
  }
  if (!serve.empty() && access((o.bin_dir + "/swarmtrack-discovery").c_str(), X_OK) != 0) {
    std::cerr << "swarmtrack world: " << o.bin_dir << "/swarmtrack-discovery not found\n";
    return 2;
  }
  supervisor::Supervisor::InstallStopSignals();
  supervisor::Supervisor s({.run_dir = o.run_dir, .log = &std::cerr, .log_name = "swarmtrack world"});
  core::Status added = serve.empty() ? core::Status::Ok() : s.Add(DiscoveryProcess(o, serve));
  if (added.ok()) added = s.Add(WorldProcess(o));
  if (!added.ok()) {
    std::cerr << "swarmtrack world: " << added.error().message << "\n";
    return 2;
  }
  if (const core::Status started = s.Start(); !started.ok()) {
    std::cerr << "swarmtrack world: " << started.error().message << "\n";
    return 1;
  }
  std::cerr << "swarmtrack world: run directory " << o.run_dir << ", domain " << o.domain << ", " << o.discovery
            << " discovery\n";
  // The run is over when the world ended for good; the discovery server (a daemon) is then stopped.
  auto world_state = [&] {
    for (const auto& c : s.States()) {
      if (c.name == "world") return c;
    }
    return supervisor::ChildState{};
  };
  while (s.Step(std::chrono::milliseconds(1000))) {
    const auto w = world_state();
    if (!w.running && !w.restart_at && w.has_exited) {
      s.Stop();
      break;
    }
  }
  if (supervisor::Supervisor::StopRequested()) return 130;
  const auto w = world_state();
  const bool ok = w.has_exited && WIFEXITED(w.last_status) && WEXITSTATUS(w.last_status) == 0;
  std::ifstream in(o.run_dir + "/result.json");
  nlohmann::json r = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (r.is_object()) {
    std::cout << "steps " << r.value("steps", 0) << " of " << r.value("total_steps", 0) << ", rmse "
              << (r["rmse_m"].is_number() ? std::to_string(r["rmse_m"].get<double>()) : std::string("n/a"))
              << " m, converged " << (r.value("converged", false) ? "yes" : "no") << ", dropped " << r["dropped"].size()
              << ", rejoined " << r["rejoined"].size() << "\nresult " << o.run_dir << "/result.json\n";
  } else {
    std::cerr << "swarmtrack world: no result (" << (w.has_exited ? supervisor::DescribeStatus(w.last_status) : "?")
              << "); logs in " << o.run_dir << "\n";
  }
  return ok ? 0 : 1;
}

}  // namespace swarmtrack::cli
