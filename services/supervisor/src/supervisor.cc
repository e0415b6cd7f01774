#include "swarmtrack/supervisor/supervisor.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <thread>

extern char** environ;

namespace swarmtrack::supervisor {
namespace {

double Seconds(const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); }

std::atomic<bool> g_stop{false};
int g_wake[2] = {-1, -1};  // self-pipe: SIGCHLD and RequestStop wake the loop

void Wake() {
  if (g_wake[1] >= 0) {
    const char c = 1;
    const ssize_t n = write(g_wake[1], &c, 1);  // full pipe: a wake-up is pending anyway
    (void)n;
  }
}

extern "C" void OnSigchld(int /*sig*/) {
  const int saved = errno;
  Wake();
  errno = saved;
}

extern "C" void OnSupervisorStopSignal(int /*sig*/) {
  const int saved = errno;
  g_stop.store(true);
  Wake();
  errno = saved;
}

void EnsureWakePipe() {
  if (g_wake[0] >= 0) return;
  if (pipe2(g_wake, O_CLOEXEC | O_NONBLOCK) != 0) {
    g_wake[0] = g_wake[1] = -1;
    return;
  }
  struct sigaction sa {};
  sa.sa_handler = OnSigchld;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART | SA_NOCLDSTOP;
  sigaction(SIGCHLD, &sa, nullptr);
}

void DrainWakePipe() {
  char buf[64];
  while (g_wake[0] >= 0 && read(g_wake[0], buf, sizeof buf) > 0) {
  }
}

bool ValidName(const std::string& n) {
  if (n.empty() || n.size() > 100) return false;
  return std::all_of(n.begin(), n.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
           c == '-';
  });
}

std::chrono::milliseconds ToMs(double s) {
  return std::chrono::milliseconds(static_cast<std::int64_t>(std::ceil(s * 1e3)));
}

std::string Quote(const std::string& a) {
  if (!a.empty() && a.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789@%+=:,./_-") ==
                        std::string::npos) {
    return a;
  }
  std::string out = "'";
  for (char c : a) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

core::Error Fail(ErrorCode c, std::string message) {
  return core::MakeError("supervisor", "", static_cast<std::int32_t>(c), std::move(message));
}

}  // namespace

const char* ToString(Restart r) {
  switch (r) {
    case Restart::kNever:
      return "never";
    case Restart::kOnFailure:
      return "on-failure";
    case Restart::kAlways:
      return "always";
  }
  return "?";
}

bool ParseRestart(const std::string& text, Restart* r) {
  if (text == "never") return (*r = Restart::kNever, true);
  if (text == "on-failure") return (*r = Restart::kOnFailure, true);
  if (text == "always") return (*r = Restart::kAlways, true);
  return false;
}

bool RestartPolicy::IsValid(std::string* why) const {
  if (!(initial_backoff_s > 0.0 && initial_backoff_s <= 3600.0)) {
    return (*why = "restart initial back-off: expected (0, 3600] s", false);
  }
  if (!(factor >= 1.0 && factor <= 100.0)) return (*why = "restart back-off factor: expected [1, 100]", false);
  if (!(max_backoff_s >= initial_backoff_s && max_backoff_s <= 3600.0)) {
    return (*why = "restart max back-off: expected [initial back-off, 3600] s", false);
  }
  if (!(stable_after_s >= 0.0 && stable_after_s <= 86400.0)) {
    return (*why = "restart stable-after: expected [0, 86400] s", false);
  }
  if (max_restarts < -1) return (*why = "max restarts: expected -1 (unbounded) or >= 0", false);
  return true;
}

double BackoffDelay(const RestartPolicy& p, int consecutive) {
  if (consecutive < 1) return 0.0;
  // factor^(k-1) overflows to inf for large k; min() then bounds it.
  const double d = p.initial_backoff_s * std::pow(p.factor, static_cast<double>(consecutive - 1));
  return std::min(p.max_backoff_s, d);
}

bool ChildSpec::IsValid(std::string* why) const {
  if (!ValidName(name)) return (*why = "child name '" + name + "': expected 1-100 of [A-Za-z0-9._-]", false);
  if (argv.empty() || argv[0].empty()) return (*why = "child " + name + ": empty command line", false);
  for (const auto& e : env) {
    const auto eq = e.find('=');
    if (eq == std::string::npos || eq == 0) {
      return (*why = "child " + name + ": environment entry '" + e + "': expected KEY=VALUE", false);
    }
  }
  std::string w;
  if (!restart.IsValid(&w)) return (*why = "child " + name + ": " + w, false);
  return true;
}

bool SupervisorOptions::IsValid(std::string* why) const {
  if (run_dir.empty()) return (*why = "supervisor: run directory required", false);
  if (!(stop_timeout_s > 0.0 && stop_timeout_s <= 600.0)) {
    return (*why = "supervisor: stop timeout: expected (0, 600] s", false);
  }
  if (death_signal < 1 || death_signal >= NSIG) return (*why = "supervisor: death signal: not a signal", false);
  return true;
}

std::string DescribeStatus(int status) {
  if (WIFEXITED(status)) return "exit status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("killed by signal ") + sigabbrev_np(WTERMSIG(status));
  return "status " + std::to_string(status);
}

std::string ShellQuote(const std::vector<std::string>& argv) {
  std::string out;
  for (const auto& a : argv) {
    if (!out.empty()) out += ' ';
    out += Quote(a);
  }
  return out;
}

Supervisor::Supervisor(SupervisorOptions options, core::Clock& clock) : options_(std::move(options)), clock_(clock) {
  EnsureWakePipe();
}

Supervisor::~Supervisor() { Stop(); }

void Supervisor::RequestStop() {
  g_stop.store(true);
  Wake();
}
bool Supervisor::StopRequested() { return g_stop.load(); }
void Supervisor::ClearStopRequest() { g_stop.store(false); }

void Supervisor::InstallStopSignals() {
  EnsureWakePipe();
  struct sigaction sa {};
  sa.sa_handler = OnSupervisorStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

void Supervisor::Say(const std::string& line) const {
  if (options_.log != nullptr) *options_.log << options_.log_name << ": " << line << std::endl;
}

core::Status Supervisor::Add(ChildSpec spec) {
  if (std::string why; !spec.IsValid(&why)) return Fail(ErrorCode::kInvalid, why);
  for (const auto& c : children_) {
    if (c.spec.name == spec.name) return Fail(ErrorCode::kInvalid, "child " + spec.name + ": duplicate name");
  }
  Child c;
  c.state.name = spec.name;
  c.spec = std::move(spec);
  children_.push_back(std::move(c));
  if (started_) {
    std::ofstream cmds(options_.run_dir + "/commands.sh", std::ios::app);
    const auto& s = children_.back().spec;
    cmds << "# " << s.name << "\n"
         << (s.env.empty() ? "" : "env " + ShellQuote(s.env) + " ") << ShellQuote(s.argv) << "\n";
    if (!stopping_) Spawn(&children_.back());
    WriteState();
  }
  return core::Status::Ok();
}

core::Status Supervisor::Start() {
  if (std::string why; !options_.IsValid(&why)) return Fail(ErrorCode::kInvalid, why);
  if (started_) return Fail(ErrorCode::kOutOfTurn, "supervisor: already started");
  std::error_code ec;
  std::filesystem::create_directories(options_.run_dir, ec);
  if (ec) return Fail(ErrorCode::kRunDir, "supervisor: run directory " + options_.run_dir + ": " + ec.message());
  {
    std::ofstream cmds(options_.run_dir + "/commands.sh", std::ios::trunc);
    if (!cmds) return Fail(ErrorCode::kRunDir, "supervisor: cannot write " + options_.run_dir + "/commands.sh");
    cmds << "#!/bin/sh\n# Exact command lines of the supervised processes (environment additions first).\n";
    for (const auto& c : children_) {
      cmds << "# " << c.spec.name << "\n"
           << (c.spec.env.empty() ? "" : "env " + ShellQuote(c.spec.env) + " ") << ShellQuote(c.spec.argv) << "\n";
    }
  }
  started_ = true;
  for (auto& c : children_) {
    if (!stopping_) Spawn(&c);
  }
  WriteState();
  return core::Status::Ok();
}

bool Supervisor::Spawn(Child* c) {
  const std::string log_path = options_.run_dir + "/" + c->spec.name + ".log";
  const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) {
    Say("cannot open " + log_path + ": " + std::strerror(errno));
    return false;
  }
  {
    const std::string head = "=== " + options_.log_name + ": start " + std::to_string(c->state.starts + 1) + " of " +
                             c->spec.name + " ===\n";
    const ssize_t n = write(fd, head.data(), head.size());
    (void)n;
  }
  // Everything the child needs is prepared before fork: after fork only async-signal-safe calls.
  std::vector<std::string> env_store;
  for (char** e = environ; e != nullptr && *e != nullptr; ++e) {
    const std::string entry = *e;
    const auto key = entry.substr(0, entry.find('='));
    const bool replaced = std::any_of(c->spec.env.begin(), c->spec.env.end(), [&](const std::string& x) {
      return x.compare(0, key.size() + 1, key + "=") == 0;
    });
    if (!replaced) env_store.push_back(entry);
  }
  for (const auto& e : c->spec.env) env_store.push_back(e);
  std::vector<char*> envp;
  for (auto& e : env_store) envp.push_back(e.data());
  envp.push_back(nullptr);
  std::vector<std::string> argv_store = c->spec.argv;
  std::vector<char*> argv;
  for (auto& a : argv_store) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t parent = getpid();
  const int death_signal = options_.death_signal;

  const pid_t pid = fork();
  if (pid < 0) {
    close(fd);
    Say("fork failed for " + c->spec.name + ": " + std::strerror(errno));
    return false;
  }
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, death_signal);
    if (getppid() != parent) _exit(126);  // the supervisor died before prctl took effect
    setpgid(0, 0);  // its own group: Ctrl-C reaches the supervisor only, and a stop reaches grandchildren
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    const int devnull = open("/dev/null", O_RDONLY);
    if (devnull >= 0) dup2(devnull, STDIN_FILENO);
    // The supervisor's handlers must not survive into the child (exec resets caught signals, but
    // the mask is inherited): unblock everything.
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    execvpe(argv[0], argv.data(), envp.data());
    const char msg[] = "swarmtrack-supervisor: exec failed\n";
    const ssize_t n = write(STDERR_FILENO, msg, sizeof msg - 1);
    (void)n;
    _exit(127);
  }
  setpgid(pid, pid);  // also from the parent: no window in which a stop misses the group
  close(fd);
  c->state.pid = pid;
  c->state.last_pid = pid;
  c->state.running = true;
  c->state.restart_at.reset();
  ++c->state.starts;
  c->started_at = clock_.Now();
  Say("started " + c->spec.name + " (pid " + std::to_string(pid) + ", start " + std::to_string(c->state.starts) +
      "): " + ShellQuote(c->spec.argv));
  return true;
}

void Supervisor::OnEnded(Child* c, int status, double cpu_s) {
  c->state.running = false;
  c->state.pid = -1;
  c->state.has_exited = true;
  c->state.last_status = status;
  c->state.ended_in_stop = stopping_;
  const bool failed = !(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  if (failed && !stopping_) ++c->state.failures;
  const double ran_s = std::chrono::duration<double>(clock_.Now() - c->started_at).count();
  c->state.cpu_s += cpu_s;
  c->state.ran_s += ran_s;
  Say(c->spec.name + " ended after " + std::to_string(ran_s) + " s (" + std::to_string(cpu_s) +
      " s of CPU): " + DescribeStatus(status));
  if (stopping_) return;
  const auto& p = c->spec.restart;
  const bool again = p.when == Restart::kAlways || (p.when == Restart::kOnFailure && failed);
  if (!again) return;
  if (ran_s >= p.stable_after_s) c->state.consecutive_restarts = 0;
  if (p.max_restarts >= 0 && c->state.consecutive_restarts >= p.max_restarts) {
    c->state.gave_up = true;
    Say("giving up on " + c->spec.name + " after " + std::to_string(c->state.consecutive_restarts) +
        " consecutive restarts");
    return;
  }
  ++c->state.consecutive_restarts;
  const double delay = BackoffDelay(p, c->state.consecutive_restarts);
  c->state.restart_at = clock_.Now() + ToMs(delay);
  Say("restarting " + c->spec.name + " in " + std::to_string(delay) + " s (restart " +
      std::to_string(c->state.consecutive_restarts) + ")");
}

void Supervisor::Reap() {
  bool changed = false;
  for (auto& c : children_) {
    if (!c.state.running) continue;
    int status = 0;
    rusage used{};
    const pid_t r = wait4(c.state.pid, &status, WNOHANG, &used);
    if (r == c.state.pid) {
      OnEnded(&c, status, Seconds(used.ru_utime) + Seconds(used.ru_stime));
      changed = true;
    } else if (r < 0 && errno == ECHILD) {  // reaped by someone else: its status is lost
      OnEnded(&c, 0x7f00, 0.0);             // "exit status 127"
      changed = true;
    }
  }
  if (changed) WriteState();
}

void Supervisor::BeginStop() {
  if (stopping_) return;
  stopping_ = true;
  kill_at_ = clock_.Now() + ToMs(options_.stop_timeout_s);
  for (auto& c : children_) {
    c.state.restart_at.reset();
    if (c.state.running) {
      Say("stopping " + c.spec.name + " (SIGTERM to process group " + std::to_string(c.state.pid) + ")");
      kill(-c.state.pid, SIGTERM);
    }
  }
}

bool Supervisor::Step(std::chrono::milliseconds max_wait) {
  Reap();
  if (g_stop.load()) BeginStop();
  const auto now = clock_.Now();
  auto wake_at = now + max_wait;
  bool running = false;
  bool pending = false;
  for (auto& c : children_) {
    if (!stopping_ && c.state.restart_at && *c.state.restart_at <= now) {
      Spawn(&c);
      WriteState();
    }
    running = running || c.state.running;
    if (c.state.restart_at) {
      pending = true;
      wake_at = std::min(wake_at, *c.state.restart_at);
    }
  }
  if (stopping_) {
    if (!running) return false;
    if (!killed_ && now >= kill_at_) {
      killed_ = true;
      for (auto& c : children_) {
        if (c.state.running) {
          Say(c.spec.name + " did not stop within " + std::to_string(options_.stop_timeout_s) + " s: SIGKILL");
          kill(-c.state.pid, SIGKILL);
        }
      }
    }
    if (!killed_) wake_at = std::min(wake_at, kill_at_);
  } else if (!running && !pending) {
    return false;
  }
  const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(wake_at - clock_.Now());
  if (wait.count() > 0) {
    pollfd pfd{g_wake[0], POLLIN, 0};
    if (g_wake[0] >= 0) {
      poll(&pfd, 1, static_cast<int>(std::min<std::int64_t>(wait.count(), 1000)));
    } else {
      // No wake pipe (pipe2 failed): bounded polling instead of event wake-ups.
      clock_.SleepFor(std::min<core::Duration>(wait, std::chrono::milliseconds(50)));
    }
  }
  DrainWakePipe();
  return true;
}

Outcome Supervisor::Run() {
  while (Step(std::chrono::milliseconds(1000))) {
  }
  Reap();
  outcome_.stop_requested = stopping_;
  outcome_.failed = 0;
  outcome_.gave_up = 0;
  for (const auto& c : children_) {
    if (c.state.gave_up) ++outcome_.gave_up;
    if (c.state.has_exited && !(WIFEXITED(c.state.last_status) && WEXITSTATUS(c.state.last_status) == 0)) {
      ++outcome_.failed;
    }
  }
  return outcome_;
}

void Supervisor::Stop() {
  if (!started_) return;
  BeginStop();
  while (Step(std::chrono::milliseconds(1000))) {
  }
}

bool Supervisor::Signal(const std::string& name, int sig) {
  for (auto& c : children_) {
    if (c.spec.name == name && c.state.running) return kill(-c.state.pid, sig) == 0;
  }
  return false;
}

core::Status Supervisor::StartAgain(const std::string& name) {
  if (!started_ || stopping_)
    return Fail(ErrorCode::kNotStartable, "supervisor: not running (not started, or stopping)");
  for (auto& c : children_) {
    if (c.spec.name != name) continue;
    if (c.state.running) return Fail(ErrorCode::kNotStartable, "child " + name + " is running");
    c.state.gave_up = false;
    c.state.consecutive_restarts = 0;
    const bool ok = Spawn(&c);
    WriteState();
    if (!ok) return Fail(ErrorCode::kNotStartable, "child " + name + ": fork failed");
    return core::Status::Ok();
  }
  return Fail(ErrorCode::kNotStartable, "no child named " + name);
}

std::optional<pid_t> Supervisor::PidOf(const std::string& name) const {
  for (const auto& c : children_) {
    if (c.spec.name == name && c.state.running) return c.state.pid;
  }
  return std::nullopt;
}

std::vector<ChildState> Supervisor::States() const {
  std::vector<ChildState> out;
  for (const auto& c : children_) out.push_back(c.state);
  return out;
}

void Supervisor::WriteState() const {
  nlohmann::json j;
  j["supervisor_pid"] = getpid();
  j["stopping"] = stopping_;
  j["children"] = nlohmann::json::array();
  for (const auto& c : children_) {
    nlohmann::json k{{"name", c.spec.name},
                     {"pid", c.state.pid},
                     {"running", c.state.running},
                     {"starts", c.state.starts},
                     {"consecutive_restarts", c.state.consecutive_restarts},
                     {"gave_up", c.state.gave_up},
                     {"cpu_s", c.state.cpu_s},
                     {"ran_s", c.state.ran_s}};
    if (c.state.has_exited) k["last_end"] = DescribeStatus(c.state.last_status);
    j["children"].push_back(k);
  }
  // Written whole then renamed: a reader never sees half a file.
  const std::string path = options_.run_dir + "/supervisor.json";
  {
    std::ofstream out(path + ".tmp", std::ios::trunc);
    out << j.dump(1) << "\n";
  }
  std::rename((path + ".tmp").c_str(), path.c_str());
}

}  // namespace swarmtrack::supervisor
