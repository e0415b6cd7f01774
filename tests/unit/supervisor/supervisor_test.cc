// The process supervisor: back-off arithmetic, restart policies, logs and command files, clean stop
// (SIGTERM, then SIGKILL for a child that ignores it), stop on a signal, and children dying with the
// supervisor. Every wait is on a process event (waitpid, the supervisor's own loop), never a sleep.

#include "swarmtrack/supervisor/supervisor.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "swarmtrack/test_support/result.h"

namespace swarmtrack::supervisor {
namespace {

using namespace std::chrono_literals;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string FreshDir(const std::string& name) {
  const std::string dir = "/tmp/swarmtrack-supervisor-test-" + name + "-" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  return dir;
}

RestartPolicy Fast(Restart when, int max_restarts) {
  RestartPolicy p;
  p.when = when;
  p.initial_backoff_s = 0.01;
  p.max_backoff_s = 0.04;
  p.max_restarts = max_restarts;
  return p;
}

TEST(Backoff, ExponentialAndBounded) {
  RestartPolicy p;
  p.initial_backoff_s = 0.5;
  p.factor = 2.0;
  p.max_backoff_s = 30.0;
  EXPECT_EQ(BackoffDelay(p, 0), 0.0);
  EXPECT_DOUBLE_EQ(BackoffDelay(p, 1), 0.5);
  EXPECT_DOUBLE_EQ(BackoffDelay(p, 2), 1.0);
  EXPECT_DOUBLE_EQ(BackoffDelay(p, 3), 2.0);
  EXPECT_DOUBLE_EQ(BackoffDelay(p, 7), 30.0);       // 32 bounded
  EXPECT_DOUBLE_EQ(BackoffDelay(p, 100000), 30.0);  // pow overflows to inf: still bounded
  for (int k = 1; k < 50; ++k) EXPECT_LE(BackoffDelay(p, k), BackoffDelay(p, k + 1)) << k;
}

TEST(Validation, NamesWhatIsWrong) {
  std::string why;
  RestartPolicy p;
  EXPECT_TRUE(p.IsValid(&why)) << why;
  p.initial_backoff_s = 0.0;
  EXPECT_FALSE(p.IsValid(&why));
  EXPECT_NE(why.find("initial back-off"), std::string::npos) << why;
  p = RestartPolicy{};
  p.max_backoff_s = 0.1;  // below the initial one
  EXPECT_FALSE(p.IsValid(&why));
  EXPECT_NE(why.find("max back-off"), std::string::npos) << why;
  p = RestartPolicy{};
  p.factor = 0.5;
  EXPECT_FALSE(p.IsValid(&why));

  ChildSpec c{"bad name", {"/bin/true"}, {}, {}};
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("bad name"), std::string::npos) << why;
  c = ChildSpec{"ok", {}, {}, {}};
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("empty command line"), std::string::npos) << why;
  c = ChildSpec{"ok", {"/bin/true"}, {"NOEQUALS"}, {}};
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("KEY=VALUE"), std::string::npos) << why;

  Supervisor s({.run_dir = FreshDir("dup")});
  EXPECT_TRUE(test::Ok(s.Add({"a", {"/bin/true"}, {}, {}})));
  why = test::Why(s.Add({"a", {"/bin/true"}, {}, {}}));
  EXPECT_FALSE(why.empty());
  EXPECT_NE(why.find("duplicate"), std::string::npos) << why;

  Supervisor none({.run_dir = ""});
  why = test::Why(none.Start());
  EXPECT_FALSE(why.empty());
  EXPECT_NE(why.find("run directory"), std::string::npos) << why;

  Restart r = Restart::kNever;
  EXPECT_TRUE(ParseRestart("always", &r));
  EXPECT_EQ(r, Restart::kAlways);
  EXPECT_FALSE(ParseRestart("sometimes", &r));
  EXPECT_EQ(r, Restart::kAlways);
}

TEST(Supervisor, CleanExitIsNotRestartedAndIsLogged) {
  const std::string dir = FreshDir("clean");
  Supervisor s({.run_dir = dir});
  std::string why;
  ASSERT_TRUE(test::Ok(s.Add({"hello",
                              {"/bin/sh", "-c", "echo \"out $GREETING\"; echo err >&2"},
                              {"GREETING=it's me"},
                              Fast(Restart::kOnFailure, 5)})));
  ASSERT_TRUE(test::Ok(s.Start()));
  const Outcome o = s.Run();
  EXPECT_EQ(o.ExitCode(), 0);
  EXPECT_FALSE(s.PidOf("hello").has_value()) << "it ended";
  EXPECT_FALSE(s.PidOf("nobody").has_value()) << "no such child";
  const auto st = s.States();
  ASSERT_EQ(st.size(), 1U);
  EXPECT_EQ(st[0].starts, 1);
  EXPECT_TRUE(st[0].has_exited);
  EXPECT_TRUE(WIFEXITED(st[0].last_status) && WEXITSTATUS(st[0].last_status) == 0);
  const std::string log = ReadFile(dir + "/hello.log");
  EXPECT_NE(log.find("out it's me"), std::string::npos) << log;
  EXPECT_NE(log.find("err"), std::string::npos) << log;
  EXPECT_NE(log.find("start 1 of hello"), std::string::npos) << log;
  // The exact command line, re-runnable by a shell: running it gives the same output.
  const std::string cmds = ReadFile(dir + "/commands.sh");
  EXPECT_NE(cmds.find("env 'GREETING=it'\\''s me' /bin/sh -c"), std::string::npos) << cmds;
  const std::string again = dir + "/again.out";
  ASSERT_EQ(std::system(("/bin/sh " + dir + "/commands.sh > " + again + " 2>&1").c_str()), 0);
  EXPECT_NE(ReadFile(again).find("out it's me"), std::string::npos) << ReadFile(again);
  EXPECT_NE(ReadFile(dir + "/supervisor.json").find("\"starts\": 1"), std::string::npos);
}

TEST(Supervisor, CrashIsRestartedUntilGivenUp) {
  const std::string dir = FreshDir("crash");
  Supervisor s({.run_dir = dir});
  std::string why;
  // Each start appends a line, so the log proves every start ran the command.
  ASSERT_TRUE(test::Ok(s.Add({"crasher", {"/bin/sh", "-c", "echo ran; exit 3"}, {}, Fast(Restart::kOnFailure, 3)})));
  ASSERT_TRUE(test::Ok(s.Start()));
  const Outcome o = s.Run();
  EXPECT_EQ(o.ExitCode(), 1);
  EXPECT_EQ(o.gave_up, 1);
  const auto st = s.States();
  EXPECT_EQ(st[0].starts, 4);  // the first start plus max_restarts
  EXPECT_TRUE(st[0].gave_up);
  EXPECT_EQ(WEXITSTATUS(st[0].last_status), 3);
  const std::string log = ReadFile(dir + "/crasher.log");
  std::size_t runs = 0;
  for (auto p = log.find("ran"); p != std::string::npos; p = log.find("ran", p + 1)) ++runs;
  EXPECT_EQ(runs, 4U) << log;
  EXPECT_NE(log.find("start 4 of crasher"), std::string::npos) << log;
}

TEST(Supervisor, KilledBySignalCountsAsFailureAndAlwaysRestartsCleanExits) {
  const std::string dir = FreshDir("always");
  Supervisor s({.run_dir = dir});
  std::string why;
  ASSERT_TRUE(test::Ok(s.Add({"selfkill", {"/bin/sh", "-c", "kill -9 $$"}, {}, Fast(Restart::kOnFailure, 1)})));
  ASSERT_TRUE(test::Ok(s.Add({"ok", {"/bin/true"}, {}, Fast(Restart::kAlways, 2)})));
  ASSERT_TRUE(test::Ok(s.Start()));
  const Outcome o = s.Run();
  const auto st = s.States();
  EXPECT_EQ(st[0].starts, 2);
  EXPECT_TRUE(WIFSIGNALED(st[0].last_status) && WTERMSIG(st[0].last_status) == SIGKILL);
  EXPECT_EQ(DescribeStatus(st[0].last_status), "killed by signal KILL");
  EXPECT_EQ(st[1].starts, 3);
  EXPECT_EQ(o.gave_up, 2);
}

TEST(Supervisor, CrashesAreCountedAndAStopEndIsNotACrash) {
  // What `launch --restart` reports: crashes (ends outside a stop) and whether the last end came from
  // the supervisor's own stop, begun without blocking from the caller's loop.
  const std::string dir = FreshDir("count");
  Supervisor s({.run_dir = dir, .stop_timeout_s = 5.0});
  std::string why;
  // Crashes twice (the marker files count its starts), then stays up until stopped.
  const std::string script = "n=$(ls " + dir + "/mark.* 2>/dev/null | wc -l); touch " + dir +
                             "/mark.$$; [ \"$n\" -ge 2 ] || exit 5; echo third-start-is-up; exec sleep 100";
  ASSERT_TRUE(test::Ok(s.Add({"flaky", {"/bin/sh", "-c", script}, {}, Fast(Restart::kOnFailure, -1)})));
  ASSERT_TRUE(test::Ok(s.Start()));
  const auto deadline = core::SteadyClock::Instance().Now() + 30s;
  while (core::SteadyClock::Instance().Now() < deadline &&
         ReadFile(dir + "/flaky.log").find("third-start-is-up") == std::string::npos)
    s.Step(50ms);
  ASSERT_NE(ReadFile(dir + "/flaky.log").find("third-start-is-up"), std::string::npos);
  EXPECT_FALSE(s.stopping());
  s.BeginStop();
  EXPECT_TRUE(s.stopping());
  while (s.Step(100ms)) {
  }
  const auto st = s.States()[0];
  EXPECT_EQ(st.starts, 3);
  EXPECT_EQ(st.failures, 2);  // the two exits 5, not the SIGTERM of the stop
  EXPECT_TRUE(st.ended_in_stop);
  EXPECT_TRUE(WIFSIGNALED(st.last_status) && WTERMSIG(st.last_status) == SIGTERM) << DescribeStatus(st.last_status);
}

TEST(Supervisor, StartAgainAfterGivingUp) {
  const std::string dir = FreshDir("again");
  Supervisor s({.run_dir = dir});
  std::string why;
  ASSERT_TRUE(test::Ok(s.Add({"once", {"/bin/sh", "-c", "exit 1"}, {}, Fast(Restart::kOnFailure, 0)})));
  why = test::Why(s.StartAgain("once"));
  EXPECT_FALSE(why.empty());  // not started yet
  ASSERT_TRUE(test::Ok(s.Start()));
  while (s.Step(100ms)) {
  }
  ASSERT_TRUE(s.States()[0].gave_up);
  why = test::Why(s.StartAgain("nobody"));
  EXPECT_FALSE(why.empty());
  EXPECT_NE(why.find("nobody"), std::string::npos);
  ASSERT_TRUE(test::Ok(s.StartAgain("once")));
  EXPECT_FALSE(s.States()[0].gave_up);
  s.Run();
  EXPECT_EQ(s.States()[0].starts, 2);
}

TEST(Supervisor, ExecFailureIsAFailedStart) {
  const std::string dir = FreshDir("exec");
  Supervisor s({.run_dir = dir});
  std::string why;
  ASSERT_TRUE(test::Ok(s.Add({"missing", {dir + "/no-such-binary"}, {}, Fast(Restart::kNever, 0)})));
  ASSERT_TRUE(test::Ok(s.Start()));
  EXPECT_EQ(s.Run().ExitCode(), 1);
  EXPECT_EQ(WEXITSTATUS(s.States()[0].last_status), 127);
  EXPECT_NE(ReadFile(dir + "/missing.log").find("exec failed"), std::string::npos);
}

TEST(Supervisor, StopTermsThenKillsAndReachesGrandchildren) {
  const std::string dir = FreshDir("stop");
  Supervisor s({.run_dir = dir, .stop_timeout_s = 0.5});
  std::string why;
  // A polite child, one that ignores SIGTERM, and one whose grandchild would outlive a plain kill.
  ASSERT_TRUE(test::Ok(s.Add({"polite", {"/bin/sleep", "100"}, {}, Fast(Restart::kAlways, -1)})));
  ASSERT_TRUE(test::Ok(s.Add({"stubborn",
                              {"/bin/sh", "-c", "trap '' TERM; echo armed; while :; do sleep 1; done"},
                              {},
                              Fast(Restart::kAlways, -1)})));
  ASSERT_TRUE(test::Ok(s.Add({"parent",
                              {"/bin/sh", "-c", "sleep 100 & echo $! > " + dir + "/grandchild.pid; wait"},
                              {},
                              Fast(Restart::kAlways, -1)})));
  ASSERT_TRUE(test::Ok(s.Start()));
  // The stubborn child must have installed its trap before the stop, or SIGTERM would just kill it.
  const auto deadline = core::SteadyClock::Instance().Now() + 30s;
  while (core::SteadyClock::Instance().Now() < deadline &&
         (ReadFile(dir + "/stubborn.log").find("armed") == std::string::npos ||
          ReadFile(dir + "/grandchild.pid").empty())) {
    s.Step(50ms);  // the supervisor's own loop: wakes on child events, at most every 50 ms
  }
  ASSERT_NE(ReadFile(dir + "/stubborn.log").find("armed"), std::string::npos);
  const pid_t grandchild = static_cast<pid_t>(std::stol(ReadFile(dir + "/grandchild.pid")));
  s.Stop();
  const auto st = s.States();
  for (const auto& c : st) EXPECT_FALSE(c.running) << c.name;
  EXPECT_EQ(st[0].starts, 1);  // no restart during a stop
  EXPECT_TRUE(WIFSIGNALED(st[0].last_status) && WTERMSIG(st[0].last_status) == SIGTERM);
  EXPECT_TRUE(WIFSIGNALED(st[1].last_status) && WTERMSIG(st[1].last_status) == SIGKILL)
      << DescribeStatus(st[1].last_status);
  // The grandchild got the group's SIGTERM: it is gone (or a zombie of init, never running).
  std::string stat = ReadFile("/proc/" + std::to_string(grandchild) + "/stat");
  EXPECT_TRUE(stat.empty() || stat.find(") Z") != std::string::npos) << stat;
}

TEST(Supervisor, StopSignalEndsTheRun) {
  Supervisor::ClearStopRequest();
  const std::string dir = FreshDir("signal");
  Supervisor::InstallStopSignals();
  Supervisor s({.run_dir = dir, .stop_timeout_s = 5.0});
  std::string why;
  // The child itself sends the supervisor (its parent) SIGTERM, as an operator would.
  ASSERT_TRUE(test::Ok(
      s.Add({"operator", {"/bin/sh", "-c", "kill -TERM $PPID; exec sleep 100"}, {}, Fast(Restart::kAlways, -1)})));
  ASSERT_TRUE(test::Ok(s.Start()));
  const Outcome o = s.Run();
  EXPECT_TRUE(o.stop_requested);
  EXPECT_EQ(o.ExitCode(), 130);
  EXPECT_EQ(s.States()[0].starts, 1);
  EXPECT_FALSE(s.States()[0].running);
  Supervisor::ClearStopRequest();
  signal(SIGTERM, SIG_DFL);
  signal(SIGINT, SIG_DFL);
}

TEST(Supervisor, ChildrenDieWithTheSupervisor) {
  // This test process adopts orphans (subreaper), so it can wait for the supervisor's child
  // after the supervisor itself was SIGKILLed: no polling of /proc.
  ASSERT_EQ(prctl(PR_SET_CHILD_SUBREAPER, 1), 0);
  const std::string dir = FreshDir("pdeath");
  std::filesystem::create_directories(dir);
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t sup = fork();
  ASSERT_GE(sup, 0);
  if (sup == 0) {
    close(ready[0]);
    Supervisor s({.run_dir = dir});
    std::string why;
    if (!s.Add({"orphan", {"/bin/sh", "-c", "trap '' TERM; echo armed; exec sleep 100"}, {}, Fast(Restart::kNever, 0)})
             .ok() ||
        !s.Start().ok()) {
      _exit(3);
    }
    // The child is past its PR_SET_PDEATHSIG once it runs its command (it prints "armed").
    while (ReadFile(dir + "/orphan.log").find("armed") == std::string::npos) s.Step(20ms);
    const pid_t child = s.PidOf("orphan").value_or(-1);
    if (write(ready[1], &child, sizeof child) != sizeof child) _exit(4);
    s.Run();
    _exit(0);
  }
  close(ready[1]);
  pid_t child = -1;
  ASSERT_EQ(read(ready[0], &child, sizeof child), static_cast<ssize_t>(sizeof child));
  ASSERT_GT(child, 0);
  ASSERT_EQ(kill(sup, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(sup, &status, 0), sup);
  // The orphan is re-parented to us; PR_SET_PDEATHSIG (SIGKILL) ends it.
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << DescribeStatus(status);
  prctl(PR_SET_CHILD_SUBREAPER, 0);
}

}  // namespace
}  // namespace swarmtrack::supervisor
