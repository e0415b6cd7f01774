#include "swarmtrack/radio/hop_schedule.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "swarmtrack/core/check.h"

namespace swarmtrack::radio {
namespace {

/// t + n hops, saturated at the clock's range: a hostile stamp near its end must not overflow.
core::TimePoint After(core::TimePoint t, std::int64_t hops, std::int64_t hop_ns) {
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  const std::int64_t base = t.time_since_epoch().count();
  if (hops > 0 && hop_ns > 0 && hops > kMax / hop_ns) return core::TimePoint::max();
  const std::int64_t offset = hops * hop_ns;
  if (base > kMax - offset) return core::TimePoint::max();
  return core::TimePoint{core::Duration(base + offset)};
}

}  // namespace

HopSchedule::HopSchedule(double dt_s, int rounds_per_step, double budget_fraction)
    : dt_s_(dt_s), rounds_(rounds_per_step) {
  SWARMTRACK_CHECK(std::isfinite(dt_s) && dt_s > 0.0, "HopSchedule: dt must be > 0 (got " + std::to_string(dt_s) + ")");
  SWARMTRACK_CHECK(rounds_per_step >= 1, "HopSchedule: at least one round per step");
  SWARMTRACK_CHECK(budget_fraction > 0.0 && budget_fraction < 1.0, "HopSchedule: the budget must be inside the step");
  // At least 1 ns, so that a (pathologically) short step still orders its hops.
  hop_ns_ =
      std::max<std::int64_t>(1, std::llround(budget_fraction * dt_s * 1e9 / static_cast<double>(rounds_per_step + 1)));
}

core::TimePoint HopSchedule::StepStart(std::uint64_t k) const {
  return core::TimePoint{core::Duration(std::llround(static_cast<double>(k) * dt_s_ * 1e9))};
}

Hop HopSchedule::State(core::TimePoint step_start) const { return {step_start, After(step_start, 1, hop_ns_)}; }

Hop HopSchedule::Round(core::TimePoint step_start, int round) const {
  const std::int64_t r = round < 0 ? 0 : round;
  return {After(step_start, r + 1, hop_ns_), After(step_start, r + 2, hop_ns_)};
}

}  // namespace swarmtrack::radio
