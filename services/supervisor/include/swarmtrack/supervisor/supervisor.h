#pragma once
/// A small process supervisor: starts child processes with their output in log files, restarts
/// them when they crash (exponential back-off, bounded), stops them cleanly (SIGTERM to each child's
/// process group, a grace period, then SIGKILL) and makes them die with the supervisor
/// (PR_SET_PDEATHSIG). The exact command line of every child is written to the run directory.
///
/// Used by `swarmtrack vehicle` / `swarmtrack world` (one host's processes) and by `swarmtrack
/// launch` (the whole swarm on one machine, `--restart`). Single-threaded: create, Add(), Start(), then either Run()
/// (blocks until every child ended for good or a stop was requested) or call Step() from your own loop. Fork from a
/// thread that lives as long as the supervisor: PR_SET_PDEATHSIG fires when the forking *thread* ends.
///
/// Files in `SupervisorOptions::run_dir`:
///   <name>.log      the child's stdout+stderr; appended across restarts, each start headed by a
///                   line "=== swarmtrack-supervisor: start K of <name>, pid P ===";
///   commands.sh     one line per child, its exact environment additions and argv, shell-quoted
///                   (a child can be started again by hand from it);
///   supervisor.json the state of every child (pid, starts, last exit), rewritten at every change.
///
/// Process-wide effects: a SIGCHLD handler (wakes the loop; reaping is by pid, so other children of
/// the host process are left alone) and, with InstallStopSignals(), SIGINT/SIGTERM handlers.

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "swarmtrack/core/clock.h"
#include "swarmtrack/core/result.h"

namespace swarmtrack::supervisor {

/// Codes of the supervisor's errors (core::Error source "supervisor").
enum class ErrorCode : std::int32_t {
  kOk = 0,            ///< no error
  kInvalid = 1,       ///< a child spec or the options fail their IsValid(), a duplicate name
  kRunDir = 2,        ///< the run directory or commands.sh cannot be written
  kNotStartable = 3,  ///< StartAgain: not running, the child is running or unknown, or its start failed
  kOutOfTurn = 4,     ///< Start() called twice
};

/// When a child that ended is started again.
enum class Restart {
  kNever,      ///< never
  kOnFailure,  ///< when it exited non-zero or was killed by a signal (default)
  kAlways,     ///< whenever it ends, also with exit status 0
};
const char* ToString(Restart r);
/// "never" | "on-failure" | "always"; false (and *r untouched) for anything else.
bool ParseRestart(const std::string& text, Restart* r);

/// Restart back-off: the k-th consecutive restart (k = 1, 2, ...) waits
/// min(max_backoff_s, initial_backoff_s * factor^(k-1)). A child that ran at least stable_after_s
/// before it ended counts as healthy again: its next restart is k = 1.
struct RestartPolicy {
  Restart when = Restart::kOnFailure;
  double initial_backoff_s = 0.5;  ///< s, > 0
  double factor = 2.0;             ///< >= 1
  double max_backoff_s = 30.0;     ///< s, >= initial_backoff_s (the bound)
  double stable_after_s = 30.0;    ///< s, >= 0
  /// Consecutive restarts after which the child is given up (-1: never give up).
  int max_restarts = 10;
  bool IsValid(std::string* why) const;
};

/// Delay before the `consecutive`-th consecutive restart (1-based), s. 0 for consecutive < 1.
double BackoffDelay(const RestartPolicy& policy, int consecutive);

/// One supervised process.
struct ChildSpec {
  std::string name;               ///< unique; [A-Za-z0-9._-]+ (names the log file)
  std::vector<std::string> argv;  ///< argv[0]: a path (absolute or relative) or a name looked up in PATH
  std::vector<std::string> env;   ///< "KEY=VALUE" added to (or replacing in) the supervisor's environment
  RestartPolicy restart;
  bool IsValid(std::string* why) const;
};

struct SupervisorOptions {
  /// Directory of the logs, commands.sh and supervisor.json (created if missing). Required.
  std::string run_dir;
  /// Grace period between SIGTERM and SIGKILL at a stop, s (> 0).
  double stop_timeout_s = 5.0;
  /// Signal a child gets when the supervisor dies (PR_SET_PDEATHSIG). SIGKILL: even a child that
  /// ignores or blocks SIGTERM does not outlive it.
  int death_signal = 9;  // SIGKILL
  /// Where the supervisor reports starts, ends, restarts and give-ups (nullptr: nowhere).
  std::ostream* log = nullptr;
  /// Prefix of those lines.
  std::string log_name = "swarmtrack-supervisor";
  bool IsValid(std::string* why) const;
};

/// What happened to one child so far.
struct ChildState {
  std::string name;
  pid_t pid = -1;       ///< running: its pid (= its process group id); else -1
  pid_t last_pid = -1;  ///< pid of the last start, also after it ended (-1: never started)
  bool running = false;
  int starts = 0;  ///< successful fork+exec attempts
  int consecutive_restarts = 0;
  /// Ends that were failures (non-zero exit or a signal) while no stop was in progress: crashes.
  int failures = 0;
  /// The last end came while a stop was in progress (the supervisor's SIGTERM, or SIGKILL after the
  /// grace period).
  bool ended_in_stop = false;
  bool gave_up = false;     ///< exceeded max_restarts; not started again
  bool has_exited = false;  ///< `last_status` is valid
  int last_status = 0;      ///< waitpid status of the last end
  /// CPU time (user + system, s) and wall time (s) of every start that ended, summed: a process
  /// that spins instead of waiting shows cpu_s close to ran_s (an idle one a few percent).
  double cpu_s = 0.0;
  double ran_s = 0.0;
  std::optional<core::TimePoint> restart_at;  ///< scheduled restart, if any
};

/// "exit status N" / "killed by signal NAME" for a waitpid status.
std::string DescribeStatus(int wait_status);
/// A shell-quoted command line (single quotes where needed), e.g. for commands.sh.
std::string ShellQuote(const std::vector<std::string>& argv);

/// Result of Run().
struct Outcome {
  bool stop_requested = false;  ///< ended by RequestStop() / a stop signal
  int failed = 0;               ///< children whose last end was a failure (non-zero or signal)
  int gave_up = 0;              ///< children given up after max_restarts
  /// Exit status for a command built on the supervisor: 0 all clean, 130 stopped by request, else 1.
  int ExitCode() const { return stop_requested ? 130 : (failed > 0 || gave_up > 0 ? 1 : 0); }
};

class Supervisor {
 public:
  /// Children's start times, back-off and stop deadlines are read from `clock` (it must outlive
  /// the supervisor); waiting for children is by poll(2) on their exit, so `clock` is the host's.
  explicit Supervisor(SupervisorOptions options, core::Clock& clock = core::SteadyClock::Instance());
  /// Stops every running child (Stop()).
  ~Supervisor();
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  /// Registers a child (before or after Start(); after Start() it is started at once). An error
  /// (kInvalid) on an invalid spec or a duplicate name.
  core::Status Add(ChildSpec spec);
  /// Creates the run directory, writes commands.sh and starts every registered child. An error
  /// (kRunDir) when the run directory cannot be written (a child whose exec fails is an ordinary
  /// failed start: exit status 127 in its log, restarted per its policy).
  core::Status Start();

  /// One pass of the loop: reaps children that ended, schedules or performs restarts, advances a
  /// stop in progress; blocks at most `max_wait` (woken early by SIGCHLD or RequestStop()).
  /// Returns false once nothing is left to do (no child running or scheduled).
  bool Step(std::chrono::milliseconds max_wait);
  /// Step() until it returns false. A requested stop ends the run after every child ended.
  Outcome Run();

  /// Asks for a clean stop (every child: SIGTERM to its group, stop_timeout_s, SIGKILL); no restarts
  /// after it. Async-signal-safe and callable from any thread; the loop does the work.
  static void RequestStop();
  static bool StopRequested();
  /// Forgets a stop request (a later Supervisor in the same process, tests).
  static void ClearStopRequest();
  /// SIGINT and SIGTERM call RequestStop().
  static void InstallStopSignals();

  /// Stops every child now (blocking, at most stop_timeout_s + the time to reap after SIGKILL).
  void Stop();
  /// Begins the same stop without blocking (SIGTERM now; Step() reaps, sends SIGKILL after
  /// stop_timeout_s and returns false once every child ended); no restarts after it. For a caller
  /// that ends a run for its own reasons (e.g. `launch` when the world finished) while its loop
  /// keeps calling Step().
  void BeginStop();
  bool stopping() const { return stopping_; }
  /// Sends `sig` to the child's process group (fault injection, tests). False if not running.
  bool Signal(const std::string& name, int sig);
  /// Starts a child that is not running now (ended, given up or waiting for its back-off), with
  /// a fresh back-off count: an operator's "start it again". An error (kNotStartable) if it is
  /// running, unknown or a stop is in progress.
  core::Status StartAgain(const std::string& name);
  /// Current pid of a running child; nullopt if no child of that name is running.
  std::optional<pid_t> PidOf(const std::string& name) const;
  std::vector<ChildState> States() const;
  const SupervisorOptions& options() const { return options_; }

 private:
  struct Child {
    ChildSpec spec;
    ChildState state;
    core::TimePoint started_at{};
  };
  bool Spawn(Child* c);
  void Reap();
  void OnEnded(Child* c, int status, double cpu_s);
  void WriteState() const;
  void Say(const std::string& line) const;

  SupervisorOptions options_;
  core::Clock& clock_;
  std::vector<Child> children_;
  bool started_ = false;
  bool stopping_ = false;
  bool killed_ = false;
  core::TimePoint kill_at_{};
  Outcome outcome_;
};

}  // namespace swarmtrack::supervisor
