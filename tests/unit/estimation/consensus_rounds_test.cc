// estimation::ConsensusRounds on a fake clock: what a step and a round wait for, when they give up,
// whom they drop and take back, which packets a round uses. Packets go through the same hooks, in
// the same order, as in the estimator service's transport (Validate, CheckWriter, ConsensusArrived
// when in range, Deliver when taken), at scripted times on a FakeClock; core::WaitUntil plays the
// service's wait, its poll advancing the fake clock to the next arrival.
#include "swarmtrack/estimation/consensus_rounds.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <limits>
#include <vector>

#include "swarmtrack/core/clock.h"

namespace swarmtrack::estimation {
namespace {

using namespace std::chrono_literals;
using protocol::ConsensusPacket;
using Verdict = ConsensusRounds::WriterVerdict;

constexpr std::size_t kVehicles = 3;  // self 0, neighbours 1 and 2
constexpr int kRounds = 3;
constexpr core::Duration kBudget = 100ms;

ConsensusPacket Packet(VehicleId sender, std::uint64_t step, std::uint8_t round, double mass = 1.0) {
  ConsensusPacket p;
  p.header.sender = sender;
  p.header.sequence = 1 + step * 16 + round;
  p.step = step;
  p.exchange = protocol::Exchange::kMeasurementWls;
  p.round = round;
  p.sender_position = Vec3(1.0 * sender, 0.0, 0.0);
  p.degree = 2;
  p.mass_size = 1;
  p.mass[0] = mass;
  return p;
}

/// The estimator's reader, with a script of arrivals on a fake clock.
class Harness {
 public:
  Harness()
      : rounds_({.self = 0, .vehicles = kVehicles, .rounds_per_step = kRounds, .step_budget = kBudget}),
        clock_(core::TimePoint{} + 1s) {}

  /// The packet reaches the reader at `at` from DDS writer `writer` (`in_range`: within C_r; `lost`:
  /// the emulated loss drops it after the range filter).
  void At(core::TimePoint at, const ConsensusPacket& p, std::uint64_t writer = 0, bool in_range = true,
          bool lost = false) {
    script_.push_back({at, p, writer == 0 ? 100 + p.header.sender : writer, in_range, lost});
    std::stable_sort(script_.begin(), script_.end(), [](const Arrival& a, const Arrival& b) { return a.at < b.at; });
  }
  /// What the service's transport does with one sample; returns whether it was delivered.
  bool Receive(const ConsensusPacket& p, std::uint64_t writer, bool in_range = true, bool lost = false) {
    std::string why;
    if (!rounds_.Validate(p, &why)) return (last_rejection_ = why, false);
    if (rounds_.CheckWriter(p, writer) != Verdict::kNew) return (last_rejection_ = "writer check", false);
    if (!in_range) return false;
    rounds_.ConsensusArrived(p);
    if (lost) return false;
    rounds_.Deliver(p);
    return true;
  }
  /// The service's poll: blocks for at most `timeout`, i.e. moves the fake clock to the next arrival
  /// (delivering every packet due by then) or by the timeout.
  void Poll(core::Duration timeout) {
    const core::TimePoint until = clock_.Now() + timeout;
    if (next_ < script_.size() && script_[next_].at <= until) {
      clock_.SleepUntil(script_[next_].at);
    } else {
      clock_.SleepUntil(until);
    }
    while (next_ < script_.size() && script_[next_].at <= clock_.Now()) {
      const Arrival& a = script_[next_++];
      Receive(a.packet, a.writer, a.in_range, a.lost);
    }
  }
  /// The service's wait for a round (or states): until `done` or the step's deadline.
  bool Wait(const std::function<bool()>& done) {
    return core::WaitUntil(
        clock_, rounds_.deadline(), [this](core::Duration t) { Poll(t); }, done);
  }
  /// Step k with the states of `in_range` (in range) and `out_of_range` vehicles already arrived.
  void BeginStep(std::uint64_t k, const std::vector<VehicleId>& in_range,
                 const std::vector<VehicleId>& out_of_range = {}) {
    rounds_.BeginStep(k, clock_.Now());
    for (VehicleId j : in_range) rounds_.StateArrived(j, k, true);
    for (VehicleId j : out_of_range) rounds_.StateArrived(j, k, false);
  }
  /// One round: the own packet written now, the wait, the end.
  ConsensusRounds::RoundResult Round(std::uint64_t k, std::uint8_t round) {
    ConsensusPacket own = Packet(0, k, round);
    own.send_mono_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(clock_.Now().time_since_epoch()).count();
    rounds_.BeginRound(own, clock_.Now());
    last_wait_complete_ = Wait([this] { return rounds_.Missing() == 0; });
    return rounds_.EndRound(clock_.Now());
  }

  ConsensusRounds rounds_;
  core::FakeClock clock_;
  bool last_wait_complete_ = false;
  std::string last_rejection_;

 private:
  struct Arrival {
    core::TimePoint at;
    ConsensusPacket packet;
    std::uint64_t writer;
    bool in_range;
    bool lost;
  };
  std::vector<Arrival> script_;
  std::size_t next_ = 0;
};

std::vector<VehicleId> Senders(const std::vector<ConsensusPacket>& inbox) {
  std::vector<VehicleId> s;
  for (const auto& p : inbox) s.push_back(p.header.sender);
  std::sort(s.begin(), s.end());
  return s;
}

TEST(ConsensusRounds, EveryOtherVehicleStartsAlive) {
  ConsensusRounds r({.self = 1, .vehicles = 4, .rounds_per_step = 1, .step_budget = kBudget});
  EXPECT_EQ(r.alive(), (std::set<VehicleId>{0, 2, 3}));
}

TEST(ConsensusRounds, DeadlineIsTheStepStartPlusTheBudget) {
  Harness h;
  h.clock_.Advance(7ms);
  const core::TimePoint start = h.clock_.Now();
  h.BeginStep(4, {1, 2});
  EXPECT_EQ(h.rounds_.step(), 4U);
  EXPECT_EQ(h.rounds_.deadline(), start + kBudget);
}

TEST(ConsensusRounds, RoundCompletesWhenEveryExpectedPacketArrived) {
  Harness h;
  const core::TimePoint t0 = h.clock_.Now();
  h.BeginStep(0, {1, 2});
  ConsensusPacket p1 = Packet(1, 0, 0);
  ConsensusPacket p2 = Packet(2, 0, 0);
  // Peers' writes stamped 1 ms and 2 ms after the own one; they arrive at 3 ms and 5 ms.
  const auto t0_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(t0.time_since_epoch()).count();
  p1.send_mono_ns = t0_ns + 1'000'000;
  p2.send_mono_ns = t0_ns + 2'000'000;
  h.At(t0 + 3ms, p1);
  h.At(t0 + 5ms, p2);
  const auto r = h.Round(0, 0);
  EXPECT_TRUE(h.last_wait_complete_);
  EXPECT_TRUE(r.complete);
  EXPECT_EQ(h.clock_.Now(), t0 + 5ms) << "the round waits for the last packet, not for the deadline";
  EXPECT_TRUE(r.dropped.empty());
  EXPECT_EQ(Senders(r.inbox), (std::vector<VehicleId>{1, 2}));
  ASSERT_TRUE(r.latency_us.has_value());
  EXPECT_DOUBLE_EQ(*r.latency_us, 5000.0);
  ASSERT_TRUE(r.after_last_write_us.has_value());
  EXPECT_DOUBLE_EQ(*r.after_last_write_us, 3000.0);  // 5 ms - the latest write (2 ms)
  EXPECT_EQ(h.rounds_.round_timeouts(), 0U);
}

TEST(ConsensusRounds, UnstampedPacketGivesNoLatencyAfterLastWrite) {
  Harness h;
  h.BeginStep(0, {1});
  h.rounds_.EndStateWait();                     // 2 sent no state: dropped
  h.At(h.clock_.Now() + 1ms, Packet(1, 0, 0));  // send_mono_ns 0: unknown
  const auto r = h.Round(0, 0);
  EXPECT_TRUE(r.complete);
  EXPECT_TRUE(r.latency_us.has_value());
  EXPECT_FALSE(r.after_last_write_us.has_value());
}

TEST(ConsensusRounds, RoundDeadlineWithAPeerMissingDropsItAndTheNextRoundGoesOnWithout) {
  Harness h;
  const core::TimePoint t0 = h.clock_.Now();
  h.BeginStep(0, {1, 2});
  h.At(t0 + 2ms, Packet(1, 0, 0));  // 2 never sends round 0
  auto r = h.Round(0, 0);
  EXPECT_FALSE(h.last_wait_complete_);
  EXPECT_FALSE(r.complete);
  EXPECT_EQ(h.clock_.Now(), t0 + kBudget) << "the round waited until the step's deadline";
  EXPECT_EQ(r.dropped, (std::vector<VehicleId>{2}));
  EXPECT_EQ(Senders(r.inbox), (std::vector<VehicleId>{1})) << "what did arrive is used";
  EXPECT_FALSE(r.latency_us.has_value()) << "an incomplete round has no latency";
  EXPECT_EQ(h.rounds_.round_timeouts(), 1U);
  EXPECT_FALSE(h.rounds_.Alive(2));
  // Round 1 waits only for 1.
  h.At(h.clock_.Now(), Packet(1, 0, 1));
  r = h.Round(0, 1);
  EXPECT_TRUE(r.complete);
  EXPECT_TRUE(r.dropped.empty());
  EXPECT_EQ(h.rounds_.round_timeouts(), 1U);
}

TEST(ConsensusRounds, LatePacketAfterTheDeadlineIsNotUsedButTheSenderIsAliveAgain) {
  Harness h;
  const core::TimePoint t0 = h.clock_.Now();
  h.BeginStep(0, {1, 2});
  h.At(t0 + 1ms, Packet(1, 0, 0));
  h.At(t0 + kBudget + 1ms, Packet(2, 0, 0));  // 1 ms after the step's deadline
  auto r = h.Round(0, 0);
  ASSERT_EQ(r.dropped, (std::vector<VehicleId>{2}));
  h.rounds_.EndStep();
  // The next step: 2's late round-0 packet of step 0 arrives while round 0 of step 1 runs.
  h.BeginStep(1, {1, 2});
  const core::TimePoint t1 = h.clock_.Now();
  EXPECT_EQ(h.rounds_.StatesMissing(), 0U);
  h.At(t1 + 1ms, Packet(1, 1, 0));
  h.At(t1 + 2ms, Packet(2, 1, 0));
  r = h.Round(1, 0);
  EXPECT_TRUE(h.rounds_.Alive(2)) << "a packet heard in range brings its sender back";
  EXPECT_TRUE(r.complete);
  // Alive again with its state of step 1 in range, 2 was waited for: the round ended with its
  // packet of step 1 (at 2 ms), not with 1's (at 1 ms).
  EXPECT_EQ(h.clock_.Now(), t1 + 2ms);
  ASSERT_EQ(Senders(r.inbox), (std::vector<VehicleId>{1, 2}));
  for (const auto& p : r.inbox) EXPECT_EQ(p.step, 1U) << "the late packet of step 0 is never used";
}

TEST(ConsensusRounds, StateWaitDropsTheSilentVehicleAndOnlyTheExpected) {
  Harness h;
  h.BeginStep(0, {1});
  EXPECT_EQ(h.rounds_.StatesMissing(), 1U);
  const bool all = h.Wait([&] { return h.rounds_.StatesMissing() == 0; });
  EXPECT_FALSE(all);
  EXPECT_EQ(h.clock_.Now(), h.rounds_.deadline());
  // With the radio range in the network: 2 is beyond C_r by the truth, not waited for, kept alive.
  const ConsensusRounds::Expected only_1 = [](VehicleId j) { return j == 1; };
  EXPECT_EQ(h.rounds_.StatesMissing(only_1), 0U);
  EXPECT_TRUE(h.rounds_.EndStateWait(only_1).empty());
  EXPECT_TRUE(h.rounds_.Alive(2));
  EXPECT_EQ(h.rounds_.EndStateWait(), (std::vector<VehicleId>{2}));
  EXPECT_FALSE(h.rounds_.Alive(2));
  EXPECT_EQ(h.rounds_.StatesMissing(), 0U) << "a dropped vehicle is not waited for";
}

TEST(ConsensusRounds, StateFromBeyondRangeCountsAsAliveButIsNotWaitedForInARound) {
  Harness h;
  h.BeginStep(0, {1}, {2});
  EXPECT_EQ(h.rounds_.StatesMissing(), 0U) << "an out-of-range state still says its sender is alive";
  EXPECT_EQ(h.rounds_.Missing(), 1U) << "the round waits for 1 only";
  h.At(h.clock_.Now() + 1ms, Packet(1, 0, 0));
  const auto r = h.Round(0, 0);
  EXPECT_TRUE(r.complete);
  EXPECT_TRUE(h.rounds_.Alive(2));
}

TEST(ConsensusRounds, LostPacketStillCompletesTheRound) {
  // Whether a packet is waited for does not depend on the loss draw: a lost one has arrived.
  Harness h;
  h.BeginStep(0, {1, 2});
  h.At(h.clock_.Now() + 1ms, Packet(1, 0, 0));
  h.At(h.clock_.Now() + 2ms, Packet(2, 0, 0), 0, true, /*lost=*/true);
  const auto r = h.Round(0, 0);
  EXPECT_TRUE(r.complete);
  EXPECT_EQ(Senders(r.inbox), (std::vector<VehicleId>{1}));
}

TEST(ConsensusRounds, DuplicateIsRejectedAndAConflictUsesNeitherCopy) {
  Harness h;
  h.BeginStep(0, {1, 2});
  const ConsensusPacket p1 = Packet(1, 0, 0, 1.0);
  EXPECT_TRUE(h.Receive(p1, 101));
  EXPECT_FALSE(h.Receive(p1, 101)) << "the same packet again";
  EXPECT_EQ(h.rounds_.duplicates(), 1U);
  ConsensusPacket p1b = p1;
  p1b.header.sequence += 1000;  // sequence and stamp are not part of the fingerprint
  p1b.send_mono_ns = 42;
  EXPECT_EQ(h.rounds_.CheckWriter(p1b, 101), Verdict::kDuplicate);
  const ConsensusPacket p2 = Packet(2, 0, 0, 1.0);
  EXPECT_TRUE(h.Receive(p2, 102));
  EXPECT_EQ(h.rounds_.CheckWriter(Packet(2, 0, 0, 2.0), 102), Verdict::kConflict) << "a different mass, same key";
  EXPECT_EQ(h.rounds_.conflicts(), 1U);
  const auto r = h.Round(0, 0);
  EXPECT_TRUE(r.complete) << "the conflicted key did arrive";
  EXPECT_EQ(Senders(r.inbox), (std::vector<VehicleId>{1})) << "the first copy of a conflicted key is not used either";
  EXPECT_EQ(h.rounds_.conflicted_unused(), 1U);
}

TEST(ConsensusRounds, SecondWriterForASenderIsForeign) {
  Harness h;
  h.BeginStep(0, {1, 2});
  EXPECT_EQ(h.rounds_.CheckWriter(Packet(1, 0, 0), 11), Verdict::kNew);
  EXPECT_EQ(h.rounds_.CheckWriter(Packet(1, 0, 1), 12), Verdict::kForeign);
  EXPECT_EQ(h.rounds_.foreign_writer(), 1U);
  EXPECT_EQ(h.rounds_.CheckWriter(Packet(1, 0, 1), 11), Verdict::kNew) << "the foreign copy took no key";
}

TEST(ConsensusRounds, ValidateWindowRoundAndSender) {
  Harness h;
  h.BeginStep(5, {1, 2});
  std::string why;
  EXPECT_TRUE(h.rounds_.Validate(Packet(1, 4, 0), &why)) << why;
  EXPECT_TRUE(h.rounds_.Validate(Packet(1, 5, 2), &why)) << why;
  EXPECT_TRUE(h.rounds_.Validate(Packet(1, 6, 0), &why)) << why;
  EXPECT_FALSE(h.rounds_.Validate(Packet(1, 7, 0), &why));
  EXPECT_FALSE(h.rounds_.Validate(Packet(1, 3, 0), &why));
  EXPECT_FALSE(h.rounds_.Validate(Packet(1, ~std::uint64_t{0}, 0), &why));
  EXPECT_EQ(h.rounds_.outside_window(), 3U);
  EXPECT_FALSE(h.rounds_.Validate(Packet(1, 5, kRounds), &why));
  EXPECT_EQ(why, "round beyond the rounds of a step");
  EXPECT_FALSE(h.rounds_.Validate(Packet(0, 5, 0), &why));
  EXPECT_EQ(why, "unknown or own sender");
  EXPECT_FALSE(h.rounds_.Validate(Packet(kVehicles, 5, 0), &why));
  EXPECT_EQ(why, "unknown or own sender");
  ConsensusPacket bad = Packet(1, 5, 0);
  bad.mass[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(h.rounds_.Validate(bad, &why));
  EXPECT_EQ(h.rounds_.outside_window(), 3U) << "only window rejections are counted as such";
}

TEST(ConsensusRounds, PacketOfTheNextStepIsKeptForIt) {
  Harness h;
  h.BeginStep(0, {1, 2});
  const core::TimePoint t0 = h.clock_.Now();
  h.At(t0 + 1ms, Packet(1, 0, 0));
  h.At(t0 + 2ms, Packet(2, 1, 0));  // 2 is a step ahead already
  h.At(t0 + 3ms, Packet(2, 0, 0));
  auto r = h.Round(0, 0);
  EXPECT_EQ(Senders(r.inbox), (std::vector<VehicleId>{1, 2}));
  ASSERT_TRUE(r.complete);
  h.rounds_.EndStep();
  h.BeginStep(1, {1, 2});
  h.At(h.clock_.Now() + 1ms, Packet(1, 1, 0));
  r = h.Round(1, 0);
  EXPECT_TRUE(r.complete);
  ASSERT_EQ(Senders(r.inbox), (std::vector<VehicleId>{1, 2}));
  for (const auto& p : r.inbox) EXPECT_EQ(p.step, 1U);
}

TEST(ConsensusRounds, EndStepForgetsTheKeysOfEarlierSteps) {
  Harness h;
  h.BeginStep(0, {1, 2});
  EXPECT_EQ(h.rounds_.CheckWriter(Packet(1, 0, 0), 101), Verdict::kNew);
  h.rounds_.EndStep();
  h.BeginStep(1, {1, 2});
  EXPECT_EQ(h.rounds_.CheckWriter(Packet(1, 0, 0), 101), Verdict::kDuplicate) << "step 0 is still in the window";
  h.rounds_.EndStep();
  h.BeginStep(2, {1, 2});
  std::string why;
  EXPECT_FALSE(h.rounds_.Validate(Packet(1, 0, 0), &why)) << "outside the window once forgotten";
  EXPECT_EQ(h.rounds_.CheckWriter(Packet(1, 0, 0), 101), Verdict::kNew) << "the ledger forgot step 0";
}

TEST(ConsensusRounds, RestartedSenderRejoinsThroughItsPackets) {
  Harness h;
  h.BeginStep(0, {1});
  ASSERT_EQ(h.rounds_.EndStateWait(), (std::vector<VehicleId>{2}));
  h.At(h.clock_.Now() + 1ms, Packet(1, 0, 0));
  auto r = h.Round(0, 0);
  EXPECT_TRUE(r.complete);
  h.rounds_.EndStep();
  // Step 1: 2 is back (a state and a round-0 packet), the round waits for it again.
  h.BeginStep(1, {1, 2});
  EXPECT_EQ(h.rounds_.StatesMissing(), 0U) << "a dropped vehicle's state is not waited for";
  h.At(h.clock_.Now() + 1ms, Packet(2, 1, 0));
  h.At(h.clock_.Now() + 2ms, Packet(1, 1, 0));
  r = h.Round(1, 0);
  EXPECT_TRUE(r.complete);
  EXPECT_TRUE(h.rounds_.Alive(2));
  EXPECT_EQ(Senders(r.inbox), (std::vector<VehicleId>{1, 2}));
  // Alive with its state in range: round 1 waits for 2 again, and drops it when it stays silent.
  h.At(h.clock_.Now() + 1ms, Packet(1, 1, 1));
  r = h.Round(1, 1);
  EXPECT_FALSE(r.complete);
  EXPECT_EQ(r.dropped, (std::vector<VehicleId>{2}));
}

}  // namespace
}  // namespace swarmtrack::estimation
