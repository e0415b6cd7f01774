#pragma once
/// Figures of merit of a run and of a Monte-Carlo batch (§6).

#include <cstdint>
#include <string>
#include <vector>

#include "swarmtrack/scenario/scenario.h"
#include "swarmtrack/sim/radio.h"
#include "swarmtrack/sim/simulation.h"

namespace swarmtrack::sim {

struct RunMetrics {
  /// RMSE of |p_hat_i(t) - p(t)| over vehicles and t > metrics.steady_after_s (§6.1.2), m.
  double rmse_m = kNaN;
  /// Tracking: the team error stays below metrics.tolerance_m from convergence_time_s to the end.
  /// Rendezvous: every UAV stays within metrics.circle_tolerance_m of the target's circle.
  bool converged = false;
  double convergence_time_s = kNaN;
  /// Our reading of "the RMSE reaches the steady state": the first time the 1 s moving RMS of the
  /// team error is within 1.5 x rmse_m + 5 cm, with no later relapse above 3 x rmse_m + 10 cm, s.
  double steady_state_time_s = kNaN;
  double simulated_s = 0.0;
};

RunMetrics ComputeRunMetrics(const scenario::Scenario& scenario, const ErrorSeries& errors);

struct BatchReport {
  std::string scenario;
  int runs = 0;
  std::uint64_t seed = 0;
  int vehicles = 0;
  std::string estimator;
  double rmse_m = kNaN;            ///< mean over runs of the per-run RMSE
  double rmse_std_m = kNaN;        ///< std over runs
  double converged_fraction = 0.0;
  double convergence_time_s = kNaN;  ///< median over converged runs
  double steady_state_time_s = kNaN; ///< median over runs
  double speed_x_realtime = 0.0;   ///< simulated seconds per wall second (all runs)
  double wall_s = 0.0;
  LinkCounters radio;              ///< totals over all runs
  bool radio_delay = false;        ///< the scenario emulates a radio delay (the report then has radio.late*)
  std::uint64_t unused_packets = 0;
  std::vector<RunMetrics> per_run;
};

/// Median of the finite values, NaN if none.
double Median(std::vector<double> values);

}  // namespace swarmtrack::sim
