#include "swarmtrack/supervisor/cpu_usage.h"

#include <dirent.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>

namespace swarmtrack::supervisor {
namespace {

/// utime + stime (clock ticks) of /proc/PID/stat if its parent is `parent`.
std::optional<double> CpuTicksIfChildOf(const std::string& stat_path, pid_t parent) {
  std::ifstream in(stat_path);
  std::string line;
  if (!std::getline(in, line)) return std::nullopt;
  // The command name (field 2) is in parentheses and may hold spaces: fields resume after the last ')'.
  const auto close = line.rfind(')');
  if (close == std::string::npos) return std::nullopt;
  std::istringstream rest(line.substr(close + 1));
  std::string state;
  long long ppid = 0;
  rest >> state >> ppid;
  if (!rest || ppid != parent) return std::nullopt;
  // Fields 5..13 (pgrp .. cmajflt), then utime (14) and stime (15).
  std::string skip;
  for (int i = 0; i < 9; ++i) rest >> skip;
  unsigned long long utime = 0;
  unsigned long long stime = 0;
  rest >> utime >> stime;
  if (!rest) return std::nullopt;
  return static_cast<double>(utime + stime);
}

}  // namespace

ChildrenCpu ReadChildrenCpu(pid_t parent) {
  const double ticks_per_s = static_cast<double>(sysconf(_SC_CLK_TCK));
  ChildrenCpu c;
  double ticks = 0.0;
  // readdir, not std::filesystem: processes come and go while /proc is listed, and an entry that
  // vanished must only be skipped, never end the listing early (a partial sum).
  DIR* proc = opendir("/proc");
  if (proc == nullptr) return c;
  std::string path;
  while (const dirent* entry = readdir(proc)) {
    const std::string name = entry->d_name;
    if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
    path = "/proc/" + name + "/stat";
    // A process may end between the listing and the read: it is then simply not counted.
    if (const auto t = CpuTicksIfChildOf(path, parent)) {
      ticks += *t;
      ++c.processes;
    }
  }
  closedir(proc);
  c.cpu_s = ticks_per_s > 0 ? ticks / ticks_per_s : 0.0;
  return c;
}

std::optional<HostCpuTime> ReadHostCpuTime() {
  std::ifstream in("/proc/stat");
  std::string label;
  unsigned long long user = 0, nice = 0, system = 0, idle = 0, iowait = 0, irq = 0, softirq = 0, steal = 0;
  in >> label >> user >> nice >> system >> idle >> iowait >> irq >> softirq >> steal;
  if (!in || label != "cpu") return std::nullopt;
  const double ticks_per_s = static_cast<double>(sysconf(_SC_CLK_TCK));
  if (ticks_per_s <= 0) return std::nullopt;
  HostCpuTime t;
  t.busy_s = static_cast<double>(user + nice + system + irq + softirq + steal) / ticks_per_s;
  t.total_s = t.busy_s + static_cast<double>(idle + iowait) / ticks_per_s;
  return t;
}

RunCpuMeter::RunCpuMeter(pid_t parent, const core::Clock& clock) : parent_(parent), clock_(&clock) {}

void RunCpuMeter::Sample(std::uint64_t steps_done) {
  if (steps_done == 0) return;
  const auto host = ReadHostCpuTime();
  if (!host) return;
  const ChildrenCpu children = ReadChildrenCpu(parent_);
  Point p{steps_done, clock_->Now(), children.cpu_s, children.processes, *host};
  if (!first_) {
    first_ = p;
  } else if (p.processes == first_->processes && p.cpu_s >= first_->cpu_s) {
    // A sample taken as the run ends (children already gone, their CPU out of the sum) or after a
    // restart would make the window wrong: the window keeps the last sample of the same children.
    last_ = p;
  }
}

RunCpuWindow RunCpuMeter::Window() const {
  RunCpuWindow w;
  // Sample() only moves the end to a sample of the same children (see there).
  if (!first_ || !last_ || last_->steps <= first_->steps) return w;
  w.steps = last_->steps - first_->steps;
  w.wall_s = std::chrono::duration<double>(last_->at - first_->at).count();
  w.processes_cpu_s = last_->cpu_s - first_->cpu_s;
  const double total = last_->host.total_s - first_->host.total_s;
  // Clamped: the kernel's idle time (NO_HZ accounting) is not quite monotonic, so over a short
  // window of a busy host busy can exceed the total by a tick.
  w.host_busy_fraction = total > 0 ? std::clamp((last_->host.busy_s - first_->host.busy_s) / total, 0.0, 1.0) : 0.0;
  w.cores = static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN));
  return w;
}

}  // namespace swarmtrack::supervisor
