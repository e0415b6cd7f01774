#pragma once
// What the tests share: the environment ctest sets, files, temporary directories, and child
// processes (the services, the CLI, probes). One copy instead of one per test file.

#include <sys/types.h>

#include <chrono>
#include <string>
#include <vector>

namespace swarmtrack::test {

/// Value of the environment variable `name`, or "" when it is unset.
std::string Env(const char* name);
/// Value of the environment variable `name`, or `fallback` when it is unset or empty.
std::string Env(const char* name, const char* fallback);
/// The source tree (SWARMTRACK_SOURCE_DIR, set by swarmtrack_add_test); "" when unset.
std::string SourceDir();
/// Where the project's executables are (SWARMTRACK_BIN_DIR, set by swarmtrack_add_test); "" when unset.
std::string BinDir();

/// Whole content of `path`, or "" when it cannot be read.
std::string ReadFile(const std::string& path);
/// Comma-separated rows of `path` (no quoting), without the header line when `skip_header`.
std::vector<std::vector<std::string>> ReadCsv(const std::string& path, bool skip_header = true);

/// Creates a fresh, empty directory $TMPDIR/swarmtrack-<tag>-XXXXXX (/tmp without TMPDIR) and
/// returns its path; "" on failure. Left in place after the test, for the logs.
std::string MakeTempDir(const std::string& tag);

/// Starts `argv` (argv[0] a path, no shell) with stdout and stderr to the file `log` ("" keeps the
/// test's own); returns its pid, or -1 when it could not be started.
pid_t Spawn(const std::vector<std::string>& argv, const std::string& log);
/// As Spawn, and the child gets SIGTERM when the test process dies (PR_SET_PDEATHSIG): a test
/// killed by ctest's timeout takes e.g. netlab with it, which then removes its namespaces.
pid_t SpawnTiedToTest(const std::vector<std::string>& argv, const std::string& log);
/// Waits for `pid`; its exit status, 128 + signal when it was killed, -1 when it is not our child.
int WaitExit(pid_t pid);

struct CommandResult {
  int status = -1;     ///< exit status; -1 when it did not exit normally
  std::string output;  ///< stdout and stderr, interleaved
};
/// Runs `command` through /bin/sh and waits for it.
CommandResult RunCommand(const std::string& command);
/// Runs `argv` (no shell) in the working directory `cwd` ("" = the test's) and waits for it; one
/// still running after `timeout` is killed (SIGKILL) and reported with status -1.
CommandResult RunProgram(const std::vector<std::string>& argv, const std::string& cwd = "",
                         std::chrono::milliseconds timeout = std::chrono::minutes(10));

/// A child process whose stdout is a pipe the test reads line by line with a deadline.
/// Killed (SIGKILL) when destroyed, unless Terminate() ran.
class Child {
 public:
  explicit Child(const std::vector<std::string>& argv);
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  Child(Child&& o) noexcept;
  Child& operator=(Child&&) = delete;
  ~Child();

  bool started() const { return pid_ > 0 && fd_ >= 0; }
  /// Next line of the child's stdout, or "" on timeout or end of file.
  std::string ReadLine(std::chrono::milliseconds timeout);
  /// SIGTERM, then the exit status (-1 if it did not exit normally).
  int Terminate();
  /// Sends `signal` (e.g. SIGSTOP, SIGCONT) to the child; false if it is not running.
  bool Signal(int signal);

 private:
  pid_t pid_ = -1;
  int fd_ = -1;
  std::string buf_;
};

}  // namespace swarmtrack::test
