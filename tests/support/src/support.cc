#include "swarmtrack/test_support/support.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

extern char** environ;

namespace swarmtrack::test {

std::string Env(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr ? v : "";
}

std::string Env(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && v[0] != '\0' ? v : fallback;
}

std::string SourceDir() { return Env("SWARMTRACK_SOURCE_DIR"); }
std::string BinDir() { return Env("SWARMTRACK_BIN_DIR"); }

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::vector<std::string>> ReadCsv(const std::string& path, bool skip_header) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  std::string line;
  if (skip_header) std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    std::string c;
    while (std::getline(ls, c, ',')) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

std::string MakeTempDir(const std::string& tag) {
  std::string base = Env("TMPDIR");
  if (base.empty()) base = "/tmp";
  std::string pattern = base + "/swarmtrack-" + tag + "-XXXXXX";
  if (mkdtemp(pattern.data()) == nullptr) return "";
  return pattern;
}

namespace {
pid_t SpawnIn(const std::vector<std::string>& argv, const std::string& log, const std::string& cwd) {
  if (argv.empty()) return -1;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (!cwd.empty()) posix_spawn_file_actions_addchdir_np(&fa, cwd.c_str());
  if (!log.empty()) {
    posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  }
  std::vector<std::string> copy = argv;
  std::vector<char*> args;
  for (auto& a : copy) args.push_back(a.data());
  args.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}
}  // namespace

pid_t Spawn(const std::vector<std::string>& argv, const std::string& log) { return SpawnIn(argv, log, ""); }

pid_t SpawnTiedToTest(const std::vector<std::string>& argv, const std::string& log) {
  if (argv.empty()) return -1;
  // fork + exec rather than posix_spawn: the death signal must be set in the child.
  std::vector<std::string> copy = argv;
  std::vector<char*> args;
  for (auto& a : copy) args.push_back(a.data());
  args.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (!log.empty()) {
      const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        dup2(fd, STDOUT_FILENO);
        dup2(fd, STDERR_FILENO);
        close(fd);
      }
    }
    execv(args[0], args.data());
    _exit(127);
  }
  return pid;
}

int WaitExit(pid_t pid) {
  int status = 0;
  if (pid <= 0 || waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

namespace {
// Output of one command, collected in a file of its own (parallel tests do not share it).
std::string OutputFile() {
  const std::string dir = MakeTempDir("command");
  return dir.empty() ? "" : dir + "/output";
}
CommandResult Collect(int status, const std::string& log) {
  CommandResult r{status, ReadFile(log)};
  std::remove(log.c_str());
  rmdir(log.substr(0, log.rfind('/')).c_str());
  return r;
}
}  // namespace

CommandResult RunCommand(const std::string& command) {
  const std::string log = OutputFile();
  if (log.empty()) return {};
  const int rc = std::system((command + " > '" + log + "' 2>&1").c_str());
  return Collect(WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, log);
}

CommandResult RunProgram(const std::vector<std::string>& argv, const std::string& cwd,
                         std::chrono::milliseconds timeout) {
  const std::string log = OutputFile();
  if (log.empty()) return {};
  const pid_t pid = SpawnIn(argv, log, cwd);
  if (pid <= 0) return Collect(-1, log);
  // A deadline, not synchronisation: a child that ignores its arguments and starts working
  // (e.g. a benchmark taking --help for a value) must not hang the test.
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  for (;;) {
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0) return Collect(-1, log);
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      CommandResult c = Collect(-1, log);
      c.output += "\n(killed after the timeout)";
      return c;
    }
    usleep(5000);
  }
  return Collect(WIFEXITED(status) ? WEXITSTATUS(status) : -1, log);
}

Child::Child(const std::vector<std::string>& argv) {
  int fds[2];
  if (pipe(fds) != 0) return;
  std::vector<std::string> copy = argv;
  std::vector<char*> args;
  for (auto& a : copy) args.push_back(a.data());
  args.push_back(nullptr);
  pid_ = fork();
  if (pid_ == 0) {
    dup2(fds[1], STDOUT_FILENO);
    close(fds[0]);
    close(fds[1]);
    execv(args[0], args.data());
    _exit(127);
  }
  close(fds[1]);
  fd_ = fds[0];
}

Child::Child(Child&& o) noexcept : pid_(o.pid_), fd_(o.fd_), buf_(std::move(o.buf_)) {
  o.pid_ = -1;
  o.fd_ = -1;
}

bool Child::Signal(int signal) { return pid_ > 0 && kill(pid_, signal) == 0; }

Child::~Child() {
  if (pid_ > 0) {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
  if (fd_ >= 0) close(fd_);
}

std::string Child::ReadLine(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const auto nl = buf_.find('\n');
    if (nl != std::string::npos) {
      std::string line = buf_.substr(0, nl);
      buf_.erase(0, nl + 1);
      return line;
    }
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return "";
    pollfd p{fd_, POLLIN, 0};
    if (poll(&p, 1, static_cast<int>(left.count())) <= 0) return "";
    char tmp[256];
    const ssize_t n = read(fd_, tmp, sizeof tmp);
    if (n <= 0) return "";
    buf_.append(tmp, static_cast<std::size_t>(n));
  }
}

int Child::Terminate() {
  if (pid_ <= 0) return -1;
  kill(pid_, SIGTERM);
  int status = 0;
  waitpid(pid_, &status, 0);
  pid_ = -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace swarmtrack::test
