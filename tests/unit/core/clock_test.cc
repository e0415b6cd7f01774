// core::Clock: the fake clock moves only by hand and never back; core::WaitUntil ends on done, on
// the deadline (exactly, on a fake clock) and on a stop, and gives poll the time left.
#include "swarmtrack/core/clock.h"

#include <gtest/gtest.h>

#include <vector>

namespace swarmtrack::core {
namespace {

using namespace std::chrono_literals;

TEST(FakeClock, MovesOnlyByHandAndNeverBack) {
  FakeClock c(TimePoint{} + 5s);
  EXPECT_EQ(c.Now(), TimePoint{} + 5s);
  EXPECT_EQ(c.Now(), TimePoint{} + 5s) << "reading the time does not move it";
  c.Advance(250ms);
  EXPECT_EQ(c.Now(), TimePoint{} + 5250ms);
  c.Advance(-1s);
  EXPECT_EQ(c.Now(), TimePoint{} + 5250ms);
  c.SleepUntil(TimePoint{} + 1s);
  EXPECT_EQ(c.Now(), TimePoint{} + 5250ms) << "sleeping until the past returns at once";
  c.SleepUntil(TimePoint{} + 6s);
  EXPECT_EQ(c.Now(), TimePoint{} + 6s);
}

TEST(Seconds, TruncatesToWholeNanoseconds) {
  EXPECT_EQ(Seconds(0.5), 500ms);
  EXPECT_EQ(Seconds(2.0), 2s);
  EXPECT_EQ(Seconds(1.5e-9), 1ns);
  EXPECT_EQ(Seconds(0.0), 0ns);
}

TEST(SteadyClock, IsMonotonicAndSleepsUntilThePast) {
  Clock& c = SteadyClock::Instance();
  const TimePoint a = c.Now();
  c.SleepUntil(a - 1s);  // returns at once
  EXPECT_GE(c.Now(), a);
  EXPECT_EQ(&SteadyClock::Instance(), &c);
}

TEST(WaitUntil, EndsExactlyAtTheDeadlineAndPollsWithTheTimeLeft) {
  FakeClock c;
  std::vector<Duration> polls;
  const bool done = WaitUntil(
      c, c.Now() + 250ms,
      [&](Duration t) {
        polls.push_back(t);
        c.Advance(t);
      },
      [] { return false; });
  EXPECT_FALSE(done);
  EXPECT_EQ(c.Now(), TimePoint{} + 250ms);
  EXPECT_EQ(polls, (std::vector<Duration>{0ms, 100ms, 100ms, 50ms})) << "first 0, then at most the slice";
}

TEST(WaitUntil, EndsAsSoonAsDone) {
  FakeClock c;
  int polls = 0;
  const bool done = WaitUntil(
      c, c.Now() + 1s,
      [&](Duration t) {
        ++polls;
        c.Advance(std::min<Duration>(t, 30ms));
      },
      [&] { return c.Now() >= TimePoint{} + 60ms; });
  EXPECT_TRUE(done);
  EXPECT_EQ(c.Now(), TimePoint{} + 60ms);
  EXPECT_EQ(polls, 3);
}

TEST(WaitUntil, DoneBeforeTheFirstWaitNeedsOnePollOfZero) {
  FakeClock c;
  std::vector<Duration> polls;
  EXPECT_TRUE(WaitUntil(
      c, c.Now() + 1s, [&](Duration t) { polls.push_back(t); }, [] { return true; }));
  EXPECT_EQ(polls, (std::vector<Duration>{0ms}));
}

TEST(WaitUntil, PastDeadlineReturnsAfterOnePoll) {
  FakeClock c(TimePoint{} + 1s);
  int polls = 0;
  EXPECT_FALSE(WaitUntil(
      c, TimePoint{}, [&](Duration) { ++polls; }, [] { return false; }));
  EXPECT_EQ(polls, 1);
}

TEST(WaitUntil, StopEndsTheWait) {
  FakeClock c;
  int polls = 0;
  const bool done = WaitUntil(
      c, c.Now() + 1s,
      [&](Duration t) {
        ++polls;
        c.Advance(t);
      },
      [] { return false; }, [&] { return polls >= 2; });
  EXPECT_FALSE(done);
  EXPECT_EQ(c.Now(), TimePoint{} + 100ms) << "stopped after the second poll";
}

}  // namespace
}  // namespace swarmtrack::core
