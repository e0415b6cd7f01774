#include "swarmtrack/supervisor/cpu_usage.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>

namespace swarmtrack::supervisor {
namespace {

/// Burns CPU until killed (a volatile store per turn: a loop without side effects may be assumed to end).
[[noreturn]] void SpinForever() {
  volatile unsigned long long turns = 0;
  for (;;) turns = turns + 1;
}

TEST(RunCpuWindow, SpeedBoundIsSimulatedTimeOverCpuSpreadOnEveryCore) {
  RunCpuWindow w;
  w.steps = 600;
  w.wall_s = 16.0;
  w.processes_cpu_s = 30.0;  // 50 ms of CPU per step
  w.cores = 2;
  ASSERT_TRUE(w.valid());
  EXPECT_DOUBLE_EQ(w.cpu_ms_per_step(), 50.0);
  // 600 steps of 0.05 s = 30 s simulated; 30 s of CPU on 2 cores takes at least 15 s: at most 2x.
  EXPECT_DOUBLE_EQ(w.cpu_bound_speed_max(0.05), 2.0);
  w.cores = 4;
  EXPECT_DOUBLE_EQ(w.cpu_bound_speed_max(0.05), 4.0);
}

TEST(RunCpuWindow, EmptyWindowIsInvalidAndBoundsNothing) {
  RunCpuWindow w;
  EXPECT_FALSE(w.valid());
  EXPECT_EQ(w.cpu_ms_per_step(), 0.0);
  EXPECT_EQ(w.cpu_bound_speed_max(0.05), 0.0);
}

TEST(HostCpuTime, BusyIsPartOfTotalAndGrows) {
  const auto a = ReadHostCpuTime();
  ASSERT_TRUE(a.has_value());
  EXPECT_GT(a->total_s, 0.0);
  EXPECT_LE(a->busy_s, a->total_s);
  const auto b = ReadHostCpuTime();
  ASSERT_TRUE(b.has_value());
  EXPECT_GE(b->total_s, a->total_s);
}

// A child that spins is counted while it runs; after it ended it is not (its time left /proc).
TEST(ReadChildrenCpu, CountsARunningChildOnly) {
  const double before = ReadChildrenCpu(getpid()).cpu_s;
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) SpinForever();
  // Waits for the child's CPU to show (ticks of 10 ms), at most 20 s of wall time.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  double seen = before;
  while (seen < before + 0.1 && std::chrono::steady_clock::now() < deadline) seen = ReadChildrenCpu(getpid()).cpu_s;
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  EXPECT_GE(seen, before + 0.1) << "a spinning child's CPU never showed";
  EXPECT_LT(ReadChildrenCpu(getpid()).cpu_s, seen) << "an ended child is still counted";
}

TEST(RunCpuMeter, WindowOpensAtTheFirstStepAndCountsStepsBetweenSamples) {
  RunCpuMeter meter(getpid());
  meter.Sample(0);  // before the run: ignored
  EXPECT_FALSE(meter.Window().valid());
  meter.Sample(3);
  EXPECT_FALSE(meter.Window().valid());  // one sample is no window
  meter.Sample(10);
  meter.Sample(43);
  const RunCpuWindow w = meter.Window();
  EXPECT_EQ(w.steps, 40U);
  EXPECT_GE(w.wall_s, 0.0);
  EXPECT_GE(w.host_busy_fraction, 0.0);
  EXPECT_LE(w.host_busy_fraction, 1.0);
  EXPECT_GT(w.cores, 0);
}

// As a launch ends, the world reports its last step after the other processes are gone: that
// sample must not end the window (their CPU left the sum).
TEST(RunCpuMeter, ASampleAfterAChildEndedDoesNotEndTheWindow) {
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) SpinForever();
  RunCpuMeter meter(getpid());
  meter.Sample(1);
  const double start = ReadChildrenCpu(getpid()).cpu_s;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (ReadChildrenCpu(getpid()).cpu_s < start + 0.05 && std::chrono::steady_clock::now() < deadline) {
  }
  meter.Sample(10);
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  meter.Sample(20);
  const RunCpuWindow w = meter.Window();
  ASSERT_TRUE(w.valid()) << "the window closed on the sample without the child";
  EXPECT_EQ(w.steps, 9U);
  EXPECT_GT(w.processes_cpu_s, 0.0);
}

}  // namespace
}  // namespace swarmtrack::supervisor
