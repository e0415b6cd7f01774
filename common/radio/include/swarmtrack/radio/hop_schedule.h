#pragma once
/// When the radio hops of one lockstep step happen on the run clock: the one schedule of
/// sim::Simulation (`swarmtrack simulate`) and of the services' radio readers in a lockstep
/// `launch` (QOS.md, "Radio emulation"). Pure arithmetic on run time, no clock of its own.
///
/// Step k starts at run time t_k (its packets' stamp, llround(k dt 1e9) ns). Its radio hops are
/// the vehicle states and then the R consensus rounds of the estimator (R = rounds per step), R + 1
/// hops that must fit in the estimator's round budget B = kBudgetFraction * dt (the estimator
/// service's real-time deadline: every wait of a step ends 0.5 dt after it began). Each hop gets
/// the same slot h:
///
///     h = B / (R + 1)                                 (rounded to the nanosecond)
///     hop 0, the states:    sent at t_k,              read at t_k + h
///     hop r + 1, round r:   sent at t_k + (r + 1) h,  read at t_k + (r + 2) h     (r = 0 .. R - 1)
///
/// (a round's read is the next round's send; the last round is read at t_k + B < t_{k+1}). A packet
/// sent at s with delay d is due at s + d, or later if an earlier packet of its sender is due later
/// (first in first out, radio::DelayLine), and it is heard at the first read at or after its due
/// time: a consensus packet only at its own round's read (a round uses no packet of another round:
/// estimation::ConsensusRounds), so it is in time if due <= its read and late (never used)
/// otherwise; a vehicle state at the first state read t_j + h >= due, its own step's if due <= t_k + h,
/// else a later one. So a delay up to h costs nothing, and a longer one costs every round whose
/// packet it makes late (tracking-eight: dt = 0.05 s, R = 3, h = 6.25 ms).

#include <cstdint>

#include "swarmtrack/core/clock.h"

namespace swarmtrack::radio {

/// One packet's hop on the run clock: it leaves at `sent` (its delay counts from there) and is
/// needed by `needed`, the read of the hop it was sent for; due after that, it is late.
struct Hop {
  core::TimePoint sent{};
  core::TimePoint needed{};
};

/// The hops of a lockstep step (see the file comment).
class HopSchedule {
 public:
  /// The fraction of dt a step's radio hops take: the estimator's round budget.
  static constexpr double kBudgetFraction = 0.5;

  /// `dt_s` > 0, `rounds_per_step` >= 1, `budget_fraction` in (0, 1) (checked: validated configuration).
  HopSchedule(double dt_s, int rounds_per_step, double budget_fraction = kBudgetFraction);

  /// h, the slot of one hop.
  core::Duration hop() const { return core::Duration(hop_ns_); }
  int rounds_per_step() const { return rounds_; }
  /// t_k of step k: llround(k dt 1e9) ns, the stamp the step's packets carry.
  core::TimePoint StepStart(std::uint64_t k) const;
  /// The vehicle states of the step starting at `step_start`: {t_k, t_k + h}.
  Hop State(core::TimePoint step_start) const;
  /// Consensus round `round` (0-based within the step) of the step starting at `step_start`:
  /// {t_k + (round + 1) h, t_k + (round + 2) h}. A round beyond the step's (a packet no estimator
  /// sends; admission rejects it) gets the times the formula gives, saturated at the clock's end.
  Hop Round(core::TimePoint step_start, int round) const;

 private:
  double dt_s_;
  int rounds_;
  std::int64_t hop_ns_;
};

}  // namespace swarmtrack::radio
