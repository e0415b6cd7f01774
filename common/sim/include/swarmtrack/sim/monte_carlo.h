#pragma once
/// Monte-Carlo batches of independent runs.

#include <functional>

#include "swarmtrack/sim/metrics.h"

namespace swarmtrack::sim {

struct BatchOptions {
  int runs = 1;
  /// Index of the first run (run k uses RunSeed(seed, k)); lets one bad run be replayed alone.
  int first_run = 0;
  std::uint64_t seed = 1;
  /// Keep the full trace of run 0 (for plots).
  bool keep_first_trace = false;
  /// Called after each run with (runs done, runs total).
  std::function<void(int, int)> progress;
  /// Sees every step of the first run (e.g. a recorder); not owned, nullptr: none.
  StepObserver* first_run_observer = nullptr;
};

/// Runs `options.runs` independent runs of `scenario` on this thread, in order.
BatchReport RunBatch(const scenario::Scenario& scenario, const BatchOptions& options, Trace* first_trace = nullptr,
                     ErrorSeries* first_errors = nullptr);

}  // namespace swarmtrack::sim
