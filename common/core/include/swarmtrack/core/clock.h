#pragma once
/// Time as an input. Whatever decides by time (a step's deadline, a peer's lease) takes the time
/// from a Clock, or takes a TimePoint read from one, instead of calling std::chrono::steady_clock
/// itself: the services give it SteadyClock, unit tests a FakeClock they advance by hand, so a
/// deadline or a lease can be tested without sleeping and without depending on the host's load.

#include <chrono>
#include <functional>

namespace swarmtrack::core {

/// A point of the host's monotonic clock: std::chrono::steady_clock, CLOCK_MONOTONIC on Linux (the
/// clock of the packets' send_mono_ns stamps, shared by every process of a host), nanoseconds.
using TimePoint = std::chrono::steady_clock::time_point;
/// A span of time, nanoseconds.
using Duration = std::chrono::nanoseconds;

/// `s` seconds as a Duration, truncated to whole nanoseconds (as the services always converted
/// their options, so a deadline computed through it is the same to the nanosecond).
inline Duration Seconds(double s) { return std::chrono::duration_cast<Duration>(std::chrono::duration<double>(s)); }

/// A source of time.
class Clock {
 public:
  virtual ~Clock() = default;
  /// The current time.
  virtual TimePoint Now() const = 0;
  /// Returns once Now() >= `t` (at once if `t` has passed).
  virtual void SleepUntil(TimePoint t) = 0;
  /// Returns once `d` of this clock's time has passed (at once for d <= 0).
  void SleepFor(Duration d) { SleepUntil(Now() + d); }
};

/// The real time: std::chrono::steady_clock.
class SteadyClock final : public Clock {
 public:
  TimePoint Now() const override { return std::chrono::steady_clock::now(); }
  void SleepUntil(TimePoint t) override;
  /// One shared instance (it has no state).
  static SteadyClock& Instance();
};

/// Time that moves only when the test says so. Not thread-safe: one test thread owns it.
class FakeClock final : public Clock {
 public:
  /// Starts at `start` (default: the clock's epoch).
  explicit FakeClock(TimePoint start = TimePoint{}) : now_(start) {}
  TimePoint Now() const override { return now_; }
  /// Moves the time to `t` if that is later (a sleeper on a fake clock is the one who moves it).
  void SleepUntil(TimePoint t) override {
    if (t > now_) now_ = t;
  }
  /// Moves the time forward by `d` (a negative `d` is ignored: time never goes back).
  void Advance(Duration d) {
    if (d.count() > 0) now_ += d;
  }

 private:
  TimePoint now_;
};

/// Time elapsed on a clock since construction or Restart(): the wall-time figures of a run (solve
/// times, x real time, progress), measured on the clock the caller was given (SteadyClock by default).
class Stopwatch {
 public:
  explicit Stopwatch(const Clock& clock = SteadyClock::Instance()) : clock_(&clock), start_(clock.Now()) {}
  void Restart() { start_ = clock_->Now(); }
  /// When the stopwatch was (re)started.
  TimePoint start() const { return start_; }
  Duration Elapsed() const { return clock_->Now() - start_; }
  /// Elapsed(), s.
  double ElapsedSeconds() const { return std::chrono::duration<double>(Elapsed()).count(); }

 private:
  const Clock* clock_;
  TimePoint start_;
};

/// Repeats `poll(timeout)` until `done()`, `clock` reaching `deadline`, or `stop()` (if given);
/// returns done(). `poll` is called once with a zero timeout first, then with the time left, at most
/// `slice`; it must block for at most its timeout (on a reader's Wait; on a FakeClock, by advancing
/// it) and only while something is missing. The slice only bounds how late a stop is seen.
bool WaitUntil(Clock& clock, TimePoint deadline, const std::function<void(Duration)>& poll,
               const std::function<bool()>& done, const std::function<bool()>& stop = {},
               Duration slice = std::chrono::milliseconds(100));

}  // namespace swarmtrack::core
