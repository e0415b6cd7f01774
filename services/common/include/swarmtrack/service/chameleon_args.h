#pragma once
/// Argument checks shared by the two flying-chameleons services (header-only: only they link the
/// chameleon vehicle model).

#include <iostream>
#include <string>

#include "swarmtrack/chameleon/vehicle_model.h"
#include "swarmtrack/service/service.h"

namespace swarmtrack::service {

/// Rejects what the chameleon services do not support (--set, --realtime, --loss), checks
/// --vehicle, --step-timeout and --steps, and loads the scenario with --steps applied. Returns -1
/// on success, else the exit status (2) after printing the reason.
inline int LoadChameleonService(const std::string& name, const ServiceArgs& args, double step_timeout_s, int steps,
                                chameleon::ChameleonScenario* sc) {
  auto fail = [&name](const std::string& m) {
    std::cerr << name << ": " << m << "\n";
    return 2;
  };
  if (!args.sets.empty()) return fail("--set is not supported; edit the scenario file");
  if (args.realtime) return fail("--realtime is not supported (lockstep only)");
  if (args.loss >= 0.0) return fail("--loss is not supported by the chameleon services");
  if (args.vehicle < 0 || args.vehicle > 0xFFFF) return fail("--vehicle: expected 0..65535");
  if (!(step_timeout_s > 0.0 && step_timeout_s < 3600.0)) return fail("--step-timeout: expected (0, 3600) s");
  std::string why;
  if (!chameleon::LoadChameleonScenario(args.scenario_path, sc, &why)) return fail("--scenario: " + why);
  if (steps == 0 || steps < -1 || steps > 1000000) return fail("--steps: expected 1..1000000");
  if (steps > 0) sc->steps = steps;
  sc->vehicle.vehicle = static_cast<VehicleId>(args.vehicle);
  return -1;
}

}  // namespace swarmtrack::service
