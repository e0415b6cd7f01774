#pragma once
/// Figures drawn with gnuplot (Debian's gnuplot-nox, PNG via its pngcairo terminal). Each figure
/// is written as a .dat file plus the .gp script that draws it, so it can be redrawn or restyled.

#include <string>
#include <vector>

#include "swarmtrack/core/result.h"
#include "swarmtrack/report/error.h"
#include "swarmtrack/scenario/scenario.h"
#include "swarmtrack/sim/simulation.h"

namespace swarmtrack::report {

/// True when a `gnuplot` executable is on PATH.
bool GnuplotAvailable();

/// Runs gnuplot on `script` (cwd = its folder); an error (kNoGnuplot, kGnuplotFailed) on failure.
core::Status RunGnuplot(const std::string& script);

/// Trajectories (target and vehicles, like Fig. 5b), estimate vs target over time, tracking error
/// and, for rendezvous, the distances to the target's circle (Figs. 5a, 6). Appends the PNG paths
/// to `pngs` (may be null); an error (kCannotWrite, kNoGnuplot, kGnuplotFailed) on failure.
core::Status WriteRunPlots(const std::string& dir, const scenario::Scenario& s, const sim::Trace& trace,
                           const sim::ErrorSeries& errors, std::vector<std::string>* pngs);

}  // namespace swarmtrack::report
