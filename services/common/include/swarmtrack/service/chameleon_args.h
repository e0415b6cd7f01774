#pragma once
/// Argument checks shared by the two flying-chameleons services (header-only: only they link the
/// chameleon vehicle model).

#include <CLI/CLI.hpp>
#include <iostream>
#include <optional>
#include <string>

#include "swarmtrack/chameleon/vehicle_model.h"
#include "swarmtrack/service/service.h"

namespace swarmtrack::service {

/// Rejects what the chameleon services do not support (--set, --realtime, --loss), checks
/// --vehicle, --step-timeout and --steps, and loads the scenario with --steps applied. None on
/// success, else the exit status (2) after printing the reason.
inline std::optional<int> LoadChameleonService(const std::string& name, const ServiceArgs& args, double step_timeout_s,
                                               int steps, chameleon::ChameleonScenario* sc) {
  auto fail = [&name](const std::string& m) {
    std::cerr << name << ": " << m << "\n";
    return 2;
  };
  if (!args.sets.empty()) return fail("--set is not supported; edit the scenario file");
  if (args.realtime) return fail("--realtime is not supported (lockstep only)");
  if (args.loss >= 0.0) return fail("--loss is not supported by the chameleon services");
  if (args.vehicle < 0 || args.vehicle > 0xFFFF) return fail("--vehicle: expected 0..65535");
  if (!(step_timeout_s > 0.0 && step_timeout_s < 3600.0)) return fail("--step-timeout: expected (0, 3600) s");
  auto loaded = chameleon::LoadChameleonScenario(args.scenario_path);
  if (!loaded) return fail("--scenario: " + loaded.error().message);
  *sc = std::move(loaded).value();
  if (steps == 0 || steps < -1 || steps > 1000000) return fail("--steps: expected 1..1000000");
  if (steps > 0) sc->steps = steps;
  sc->vehicle.vehicle = static_cast<VehicleId>(args.vehicle);
  return std::nullopt;
}

/// What both chameleon services take besides ServiceArgs.
struct ChameleonOptions {
  int steps = -1;                ///< --steps (default: the scenario's)
  double step_timeout_s = 20.0;  ///< --step-timeout, s
  std::string out;               ///< --out: per-step CSV
};

/// Parses a chameleon service's command line: ServiceArgs, the ChameleonOptions and what
/// `add_options(CLI::App*)` adds; loads and checks the scenario (LoadChameleonService); defaults
/// --out to RUN_DIR/<csv_stem>_v<N>.csv with --run-dir. None to go on, else the exit status (0
/// after --help, 2 for bad arguments).
template <typename AddOptions>
std::optional<int> ParseChameleonService(int argc, char** argv, const std::string& name, const std::string& csv_stem,
                                         const std::string& csv_content, ServiceArgs* args, ChameleonOptions* opt,
                                         chameleon::ChameleonScenario* sc, AddOptions&& add_options) {
  const auto rc = ParseArgs(argc, argv, name, true, args, [&](CLI::App& app) {
    auto* a = &app;
    a->add_option("--steps", opt->steps, "number of steps (default: the scenario's)");
    a->add_option("--step-timeout", opt->step_timeout_s, "seconds to wait for a step's input before failing");
    a->add_option("--out", opt->out,
                  "per-step CSV (default with --run-dir: RUN_DIR/" + csv_stem + "_vN.csv; " + csv_content + ")");
    add_options(a);
  });
  if (rc) return *rc == 0 ? 0 : 2;  // CLI11 parse errors have their own codes: bad arguments = 2
  if (const auto bad = LoadChameleonService(name, *args, opt->step_timeout_s, opt->steps, sc)) return bad;
  if (opt->out.empty() && !args->run_dir.empty())
    opt->out = args->run_dir + "/" + csv_stem + "_v" + std::to_string(args->vehicle) + ".csv";
  return std::nullopt;
}

}  // namespace swarmtrack::service
