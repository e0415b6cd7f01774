#pragma once
// The report of a videography flight (`swarmtrack simulate` of a videography scenario): the table
// it prints and its JSON, shared by `simulate` and `swarmtrack report` of a recording, so the two
// cannot drift.

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "swarmtrack/core/result.h"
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

/// Fig. 5 per drone into `dir` (gnuplot, PNG): ψ, θ, ρ against time (mean ± std over `runs`, which
/// must hold traces), the shot's reference while filming, shot windows shaded; the PNGs' paths are
/// appended to `pngs`. An error (report/error.h) when a file cannot be written or gnuplot fails.
core::Status WriteVideographyFig5(const std::string& dir, const videography::VideographyScenario& s,
                                  const std::vector<videography::TrialResult>& runs, std::vector<std::string>* pngs);

}  // namespace swarmtrack::cli
