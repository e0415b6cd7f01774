#pragma once
// The report of a videography flight (`swarmtrack simulate` of a videography scenario): the table
// it prints and its JSON, shared by `simulate` and `swarmtrack report` of a recording, so the two
// cannot drift.

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "swarmtrack/videography/flight.h"
#include "swarmtrack/videography/planner.h"

namespace swarmtrack::cli {

/// Prints the per-shot table and the MPC figures of `results` (one per run, the same assignment)
/// to `os` and returns the JSON of `simulate --json`: per shot the mean and std over runs, the
/// separations, the MPC's solve times and budget cuts, speed (runs x `flown_s` over the runs' wall
/// time). `plan_line`: what the "plan" line says (status, objective).
nlohmann::json VideographyReport(const videography::VideographyScenario& sc, const std::string& scenario_path,
                                 const std::string& plan_line, const std::vector<videography::TrialResult>& results,
                                 double flown_s, std::ostream& os);

}  // namespace swarmtrack::cli
