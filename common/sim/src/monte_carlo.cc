#include "swarmtrack/sim/monte_carlo.h"

#include <chrono>
#include <cmath>

#include "swarmtrack/core/clock.h"

namespace swarmtrack::sim {

BatchReport RunBatch(const scenario::Scenario& scenario, const BatchOptions& options, Trace* first_trace,
                     ErrorSeries* first_errors) {
  BatchReport report;
  report.scenario = scenario.name;
  report.runs = options.runs;
  report.seed = options.seed;
  report.vehicles = scenario.vehicles;
  report.estimator = estimation::ToString(scenario.estimator.kind);
  report.radio_delay = scenario.radio.has_delay();
  const core::Stopwatch wall;
  double simulated = 0.0;
  std::vector<double> rmse;
  std::vector<double> conv;
  std::vector<double> steady;
  int converged = 0;
  for (int r = 0; r < options.runs; ++r) {
    Simulation sim(scenario, RunSeed(options.seed, options.first_run + r), r == 0 && first_trace != nullptr);
    if (r == 0) sim.set_observer(options.first_run_observer);
    sim.RunToEnd();
    if (r == 0 && options.first_run_observer != nullptr) options.first_run_observer->OnRunEnd(sim);
    const RunMetrics m = ComputeRunMetrics(scenario, sim.errors());
    report.per_run.push_back(m);
    simulated += m.simulated_s;
    if (std::isfinite(m.rmse_m)) rmse.push_back(m.rmse_m);
    if (m.converged) {
      ++converged;
      conv.push_back(m.convergence_time_s);
    }
    steady.push_back(m.steady_state_time_s);
    const LinkCounters t = sim.radio().Totals();
    report.radio.delivered += t.delivered;
    report.radio.dropped_range += t.dropped_range;
    report.radio.dropped_loss += t.dropped_loss;
    report.radio.late += t.late;
    report.radio.late_states += t.late_states;
    report.unused_packets += sim.unused_packets();
    if (r == 0 && first_trace != nullptr) *first_trace = sim.trace();
    if (r == 0 && first_errors != nullptr) *first_errors = sim.errors();
    if (options.progress) options.progress(r + 1, options.runs);
  }
  report.wall_s = wall.ElapsedSeconds();
  report.speed_x_realtime = report.wall_s > 0.0 ? simulated / report.wall_s : 0.0;
  if (!rmse.empty()) {
    double sum = 0.0;
    for (double x : rmse) sum += x;
    report.rmse_m = sum / static_cast<double>(rmse.size());
    double var = 0.0;
    for (double x : rmse) var += (x - report.rmse_m) * (x - report.rmse_m);
    report.rmse_std_m = rmse.size() > 1 ? std::sqrt(var / static_cast<double>(rmse.size() - 1)) : 0.0;
  }
  report.converged_fraction = options.runs > 0 ? static_cast<double>(converged) / options.runs : 0.0;
  report.convergence_time_s = Median(conv);
  report.steady_state_time_s = Median(steady);
  return report;
}

}  // namespace swarmtrack::sim
