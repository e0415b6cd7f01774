#include "swarmtrack/core/clock.h"

#include <algorithm>
#include <thread>

namespace swarmtrack::core {

void SteadyClock::SleepUntil(TimePoint t) { std::this_thread::sleep_until(t); }

SteadyClock& SteadyClock::Instance() {
  static SteadyClock clock;
  return clock;
}

bool WaitUntil(Clock& clock, TimePoint deadline, const std::function<void(Duration)>& poll,
               const std::function<bool()>& done, const std::function<bool()>& stop, Duration slice) {
  poll(Duration(0));
  while (!done()) {
    if (stop && stop()) return false;
    const auto left = deadline - clock.Now();
    if (left.count() <= 0) return false;
    poll(std::min(std::chrono::duration_cast<Duration>(left), slice));
  }
  return true;
}

}  // namespace swarmtrack::core
