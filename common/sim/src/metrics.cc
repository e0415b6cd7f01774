#include "swarmtrack/sim/metrics.h"

#include <algorithm>
#include <cmath>

namespace swarmtrack::sim {

double Median(std::vector<double> values) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }), values.end());
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const std::size_t m = values.size() / 2;
  return values.size() % 2 == 1 ? values[m] : 0.5 * (values[m - 1] + values[m]);
}

namespace {
/// First index from which pred holds to the end; size() if it does not hold at the end.
template <typename Pred>
std::size_t HoldsFrom(std::size_t size, Pred pred) {
  std::size_t first = size;
  for (std::size_t k = size; k-- > 0;) {
    if (!pred(k)) break;
    first = k;
  }
  return first;
}
}  // namespace

RunMetrics ComputeRunMetrics(const scenario::Scenario& scenario, const ErrorSeries& e) {
  RunMetrics m;
  const std::size_t n = e.time_s.size();
  if (n == 0) return m;
  m.simulated_s = static_cast<double>(n) * scenario.dt_s;
  double sum = 0.0;
  double count = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    if (e.time_s[k] > scenario.metrics.steady_after_s) {
      sum += e.squared_error_sum[k];
      count += e.estimating[k];
    }
  }
  if (count > 0) m.rmse_m = std::sqrt(sum / count);

  std::size_t first = n;
  if (scenario.rendezvous()) {
    first = HoldsFrom(n, [&](std::size_t k) { return e.max_circle_distance_m[k] <= scenario.metrics.circle_tolerance_m; });
  } else {
    first = HoldsFrom(n, [&](std::size_t k) {
      return std::isfinite(e.team_error_m[k]) && e.team_error_m[k] <= scenario.metrics.tolerance_m;
    });
  }
  m.converged = first < n;
  if (m.converged) m.convergence_time_s = e.time_s[first];

  if (std::isfinite(m.rmse_m)) {
    const auto window = static_cast<std::size_t>(std::max(1.0, std::round(1.0 / scenario.dt_s)));
    std::vector<double> moving(n, kNaN);
    double acc = 0.0;
    std::size_t valid = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const double x = e.team_error_m[k];
      if (std::isfinite(x)) {
        acc += x * x;
        ++valid;
      }
      if (k >= window) {
        const double old = e.team_error_m[k - window];
        if (std::isfinite(old)) {
          acc -= old * old;
          --valid;
        }
      }
      if (valid > 0) moving[k] = std::sqrt(std::max(acc, 0.0) / static_cast<double>(valid));
    }
    // Steady state: the first time the moving RMS enters the steady band, provided it never
    // relapses into the transient afterwards (a wider band: noise bursts are not transients).
    const double band = 1.5 * m.rmse_m + 0.05;
    const double relapse = 3.0 * m.rmse_m + 0.1;
    const std::size_t calm = HoldsFrom(n, [&](std::size_t k) { return std::isfinite(moving[k]) && moving[k] <= relapse; });
    for (std::size_t k = calm; k < n; ++k) {
      if (moving[k] <= band) {
        m.steady_state_time_s = std::max(0.0, e.time_s[k] - 0.5 * static_cast<double>(window) * scenario.dt_s);
        break;
      }
    }
  }
  return m;
}

}  // namespace swarmtrack::sim
