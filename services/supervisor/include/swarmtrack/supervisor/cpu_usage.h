#pragma once
/// CPU accounting of a swarm run on one host: how much CPU the processes of a launch spent per
/// lockstep step, and how busy the host was meanwhile. A lockstep run whose host is busy all the
/// time is CPU-bound: its speed cannot exceed the simulated time over its CPU time spread evenly on
/// every core, whatever the transport's latency (README, "Consensus rounds and lockstep speed").

#include <sys/types.h>

#include <cstdint>
#include <optional>

#include "swarmtrack/core/clock.h"

namespace swarmtrack::supervisor {

/// CPU time (user + system) used so far by the live children of process `parent` and how many
/// they are: every /proc/PID/stat whose parent is `parent`. A child that ended is no longer
/// counted, so sample while the children run.
struct ChildrenCpu {
  double cpu_s = 0.0;  ///< s
  int processes = 0;
};
ChildrenCpu ReadChildrenCpu(pid_t parent);

/// The host's CPU time since boot, summed over all cores (/proc/stat, line "cpu"), s.
struct HostCpuTime {
  double busy_s = 0.0;   ///< user, nice, system, irq, softirq, steal
  double total_s = 0.0;  ///< busy plus idle and iowait
};
/// nullopt when /proc/stat cannot be read or parsed.
std::optional<HostCpuTime> ReadHostCpuTime();

/// CPU used between a first and a last sample of a run, per step of the run.
struct RunCpuWindow {
  std::uint64_t steps = 0;        ///< steps done between the two samples
  double wall_s = 0.0;            ///< wall time between them, s
  double processes_cpu_s = 0.0;   ///< CPU of the children between them, s
  double host_busy_fraction = 0;  ///< the host's busy CPU over its total between them (any process), 0..1
  int cores = 0;                  ///< online cores

  bool valid() const { return steps > 0 && wall_s > 0.0 && cores > 0; }
  /// processes_cpu_s / steps, ms.
  double cpu_ms_per_step() const { return valid() ? 1e3 * processes_cpu_s / static_cast<double>(steps) : 0.0; }
  /// The speed (simulated s / wall s) a run of step `dt_s` cannot exceed with this CPU per step on
  /// `cores` cores: dt * steps / (processes_cpu_s / cores).
  double cpu_bound_speed_max(double dt_s) const {
    return valid() && processes_cpu_s > 0.0 ? dt_s * static_cast<double>(steps) * cores / processes_cpu_s : 0.0;
  }
};

/// Samples the children of `parent` and the host while a run goes on: the first Sample() with at
/// least one step done opens the window, every later one moves its end. Sampling scans /proc (one
/// read per process), so call it about once a second, not per step. A sample whose number of
/// children differs from the first one's (one ended or restarted: its CPU left the sum) does not
/// move the end.
class RunCpuMeter {
 public:
  explicit RunCpuMeter(pid_t parent, const core::Clock& clock = core::SteadyClock::Instance());
  void Sample(std::uint64_t steps_done);
  RunCpuWindow Window() const;

 private:
  struct Point {
    std::uint64_t steps = 0;
    core::TimePoint at{};
    double cpu_s = 0.0;
    int processes = 0;
    HostCpuTime host;
  };
  pid_t parent_;
  const core::Clock* clock_;
  std::optional<Point> first_;
  std::optional<Point> last_;
};

}  // namespace swarmtrack::supervisor
