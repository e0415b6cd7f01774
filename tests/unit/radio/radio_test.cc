// The emulated radio component itself (swarmtrack::radio): every decision against the documented
// formula and random stream, so a change of a key, a draw order or a rule fails here before it
// changes a simulate or launch figure.

#include "swarmtrack/radio/radio.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "swarmtrack/radio/hop_schedule.h"

namespace swarmtrack::radio {
namespace {

using std::chrono::milliseconds;

core::TimePoint At(double s) { return core::TimePoint{} + core::Seconds(s); }

TEST(RadioRange, WithinIsInclusiveAndNeverPlacesTheUnplaceable) {
  EXPECT_TRUE(Within(Vec3(0, 0, 10), Vec3(3, 4, 10), 5.0));  // exactly C_r: heard
  EXPECT_FALSE(Within(Vec3(0, 0, 10), Vec3(3, 4.001, 10), 5.0));
  EXPECT_FALSE(Within(Vec3(0, 0, 0), Vec3(0, 0, 5.5), 5.0)) << "3D distance";
  EXPECT_FALSE(Within(Vec3(kNaN, 0, 0), Vec3(0, 0, 0), 1e9));
  EXPECT_FALSE(Within(Vec3(0, 0, 0), Vec3(0, std::numeric_limits<double>::infinity(), 0), 1e300));
  EXPECT_DOUBLE_EQ(Distance(Vec3(1, 2, 3), Vec3(4, 6, 3)), 5.0);
  EXPECT_TRUE(std::isnan(Distance(Vec3(kNaN, 0, 0), Vec3(0, 0, 0))));
}

TEST(RadioLoss, ProbabilityAddsPerMetreAndClamps) {
  EXPECT_DOUBLE_EQ(LossProbability(0.1, 0.004, 25.0), 0.2);
  EXPECT_DOUBLE_EQ(LossProbability(0.1, 0.004, kNaN), 0.1) << "unknown distance: no per-metre term";
  EXPECT_DOUBLE_EQ(LossProbability(0.1, 0.0, 1e9), 0.1);
  EXPECT_DOUBLE_EQ(LossProbability(0.5, 0.01, 80.0), 1.0);
  EXPECT_DOUBLE_EQ(LossProbability(-0.5, 0.0, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(LossProbability(kNaN, 0.0, 1.0), 1.0) << "a probability that is no number loses everything";
}

TEST(RadioLoss, KeyedDrawIsTheDocumentedHash) {
  constexpr std::uint64_t kSeed = 11;
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  int lost = 0;
  for (std::uint64_t id = 1; id <= 2000; ++id) {
    const double u = KeyedUniform(kSeed, {static_cast<std::uint64_t>(StreamPurpose::kRadioLoss), 2, 3, 4, id});
    ASSERT_EQ(KeyedLoss(kSeed, 2, 3, 4, id, 0.25), u < 0.25) << "packet " << id;
    ASSERT_FALSE(KeyedLoss(kSeed, 2, 3, 4, id, 0.0));
    ASSERT_TRUE(KeyedLoss(kSeed, 2, 3, 4, id, 1.0));
    lost += KeyedLoss(kSeed, 2, 3, 4, id, 0.25) ? 1 : 0;
  }
  // Pinned: the count of this seed's 25 % pattern. Any change of the key changes it (and every
  // lossy simulate and launch figure with it).
  EXPECT_EQ(lost, 503);
}

TEST(RadioLoss, StreamDrawsOncePerPacketWhateverTheProbability) {
  constexpr std::uint64_t kSeed = 12;
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  LinkLossStreams streams(kSeed, 4);
  Rng ref1 = Rng::Stream(kSeed, StreamPurpose::kRadioLoss, {1, 4});
  Rng ref2 = Rng::Stream(kSeed, StreamPurpose::kRadioLoss, {2, 4});
  for (int i = 0; i < 500; ++i) {
    const double p = (i % 3 == 0) ? 0.0 : (i % 3 == 1 ? 1.0 : 0.5);  // p = 0 and 1 draw too
    ASSERT_EQ(streams.Draw(1, p), ref1.Uniform() < p) << "packet " << i << " of sender 1";
    if (i % 2 == 0) {
      ASSERT_EQ(streams.Draw(2, 0.5), ref2.Uniform() < 0.5) << "packet " << i << " of sender 2";
    }
  }
}

struct Packet {
  std::uint64_t id = 0;
  double p = 0.0;
};

TEST(RadioLoss, LinkLossUsesTheModelsDrawAndMeasuresDistanceOnlyWhenNeeded) {
  constexpr std::uint64_t kSeed = 13;
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  LinkLoss<Packet> none;
  int distance_calls = 0;
  auto distance = [&] { return ++distance_calls, 50.0; };
  EXPECT_FALSE(none.Lost(1, Packet{1, 1.0}, distance)) << "no model: nothing lost";

  LinkLoss<Packet> keyed;
  LossModel<Packet> m{kSeed, 4, 0.1, {}, [](const Packet& p) { return p.id; }, 2};
  keyed.Set(m);
  for (std::uint64_t id = 1; id <= 300; ++id) {
    ASSERT_EQ(keyed.Lost(3, Packet{id, 0.0}, distance), KeyedLoss(kSeed, 2, 3, 4, id, 0.1)) << "packet " << id;
  }
  EXPECT_EQ(distance_calls, 0) << "no loss per metre: the distance is not asked for";
  keyed.SetPerMetre(0.004);  // 50 m: + 0.2
  for (std::uint64_t id = 1; id <= 300; ++id) {
    ASSERT_EQ(keyed.Lost(3, Packet{id, 0.0}, distance), KeyedLoss(kSeed, 2, 3, 4, id, 0.3)) << "packet " << id;
  }
  EXPECT_EQ(distance_calls, 300);

  LinkLoss<Packet> per_packet;  // probability_of, stream draws
  per_packet.Set(LossModel<Packet>{kSeed, 4, 0.9, [](const Packet& p) { return p.p; }, {}, 0});
  Rng ref = Rng::Stream(kSeed, StreamPurpose::kRadioLoss, {3, 4});
  for (int i = 0; i < 300; ++i) {
    const double p = 0.001 * i;
    ASSERT_EQ(per_packet.Lost(3, Packet{0, p}, distance), ref.Uniform() < p) << "packet " << i;
  }
}

TEST(RadioDelay, DrawIsBasePlusJitterPlusPerMetreFromTheLinkStream) {
  constexpr std::uint64_t kSeed = 14;
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  const DelayModel model{kSeed, 7, 0.02, 1e-3, 0.005};
  EXPECT_TRUE(model.active());
  EXPECT_FALSE((DelayModel{kSeed, 7, 0.0, 0.0, 0.0}).active());
  LinkDelays d(model, 9);
  Rng ref = Rng::Stream(kSeed, StreamPurpose::kRadioDelay, {3, 7, 9});
  EXPECT_EQ(d.Draw(7, 10.0), 0.0) << "own packets cross no radio";
  for (int i = 0; i < 200; ++i) {
    const double distance = i % 4 == 0 ? kNaN : 0.5 * i;
    const double expected = 0.02 + ref.Uniform() * 0.005 + (std::isnan(distance) ? 0.0 : 1e-3 * distance);
    ASSERT_EQ(d.Draw(3, distance), expected) << "packet " << i;  // exact: the same arithmetic
    ASSERT_EQ(d.Draw(7, 1.0), 0.0) << "own packets draw nothing (the link stream is not shifted)";
  }
  // Pinned: the first jitter of this key.
  LinkDelays fresh(model, 9);
  EXPECT_NEAR(fresh.Draw(3, kNaN), 0.02 + 0.0037278174757636, 1e-15);
}

TEST(RadioDelay, LineIsFirstInFirstOutPerSenderAndCounts) {
  DelayLine<std::string> line;
  LinkCounters c1;
  LinkCounters c2;
  ASSERT_TRUE(line.Admit(1, "1a", At(0.0), 0.050, &c1));
  ASSERT_TRUE(line.Admit(1, "1b", At(0.010), 0.005, &c1));  // would be due at 0.015: waits for 1a (0.050)
  ASSERT_TRUE(line.Admit(2, "2a", At(0.010), 0.005, &c2));  // another sender: not held behind 1
  ASSERT_TRUE(line.Admit(2, "2b", At(0.011), 0.0, &c2));    // no delay of its own, but behind 2a
  EXPECT_EQ(line.size(), 4U);
  EXPECT_EQ(c1.delayed, 2U);
  EXPECT_NEAR(c1.delay_sum_s, 0.050 + 0.040, 1e-9);
  EXPECT_NEAR(c1.delay_max_s, 0.050, 1e-9);
  EXPECT_EQ(c2.delayed, 2U);
  EXPECT_NEAR(c2.delay_max_s, 0.005, 1e-9);
  EXPECT_NEAR(c2.mean_delay_s(), (0.005 + 0.004) / 2.0, 1e-9);
  ASSERT_TRUE(line.NextDue().has_value());
  EXPECT_EQ(*line.NextDue(), At(0.015));

  EXPECT_FALSE(line.PopDue(At(0.0149)).has_value()) << "nothing before its due time";
  EXPECT_EQ(line.PopDue(At(0.015)).value_or("none"), "2a");
  EXPECT_EQ(line.PopDue(At(0.015)).value_or("none"), "2b") << "equal due times keep arrival order";
  EXPECT_FALSE(line.HasDue(At(0.0499)));
  EXPECT_EQ(line.PopDue(At(1.0)).value_or("none"), "1a");
  EXPECT_EQ(line.PopDue(At(1.0)).value_or("none"), "1b");
  EXPECT_TRUE(line.empty());
  EXPECT_FALSE(line.NextDue().has_value());

  // Emptied: the FIFO starts afresh (a new packet is not held behind a delivered one's due time).
  LinkCounters c3;
  ASSERT_TRUE(line.Admit(1, "1c", At(0.0), 0.0, &c3));
  EXPECT_EQ(c3.delayed, 0U) << "no delay, none applied";
  EXPECT_EQ(line.PopDue(At(0.0)).value_or("none"), "1c");
}

TEST(RadioDelay, LineOverflowIsCountedAsLoss) {
  DelayLine<int> line;
  LinkCounters c;
  for (std::size_t i = 0; i < DelayLine<int>::kMaxHeld; ++i) ASSERT_TRUE(line.Admit(1, 0, At(0.0), 1.0, &c));
  EXPECT_FALSE(line.Admit(2, 0, At(0.0), 1.0, &c));
  EXPECT_EQ(c.dropped_loss, 1U);
  EXPECT_EQ(line.size(), DelayLine<int>::kMaxHeld);
}

std::int64_t Ns(core::TimePoint t) { return t.time_since_epoch().count(); }

TEST(HopSchedule, EachHopOfAStepHasItsSlotOfTheRoundBudget) {
  const HopSchedule s(0.05, 3);  // tracking-eight: dt = 0.05 s, 3 rounds
  EXPECT_EQ(s.hop().count(), 6'250'000) << "h = 0.5 dt / (3 + 1)";
  EXPECT_EQ(s.rounds_per_step(), 3);
  const core::TimePoint t = s.StepStart(7);
  EXPECT_EQ(Ns(t), 350'000'000) << "t_k = k dt, the stamp of the step's packets";
  EXPECT_EQ(Ns(s.State(t).sent), 350'000'000);
  EXPECT_EQ(Ns(s.State(t).needed), 356'250'000);
  for (int r = 0; r < 3; ++r) {
    EXPECT_EQ(Ns(s.Round(t, r).sent), 350'000'000 + (r + 1) * 6'250'000) << "round " << r;
    EXPECT_EQ(Ns(s.Round(t, r).needed), 350'000'000 + (r + 2) * 6'250'000) << "round " << r;
  }
  EXPECT_EQ(s.State(t).needed, s.Round(t, 0).sent) << "the states are read where round 0 is sent";
  EXPECT_EQ(s.Round(t, 1).needed, s.Round(t, 2).sent);
  EXPECT_EQ(Ns(s.Round(t, 2).needed), 350'000'000 + 25'000'000) << "the last round is read at t_k + 0.5 dt";
  EXPECT_LT(s.Round(t, 2).needed, s.StepStart(8)) << "before the next step";
  // StepStart rounds like the stamps (llround(k dt 1e9)), also where k dt is not exact in binary.
  const HopSchedule odd(0.1, 1, 0.3);
  EXPECT_EQ(Ns(odd.StepStart(3)), std::llround(3 * 0.1 * 1e9));
  EXPECT_EQ(odd.hop().count(), 15'000'000) << "0.3 dt over 2 hops";
}

TEST(HopSchedule, AHostileStampOrRoundSaturatesInsteadOfOverflowing) {
  const HopSchedule s(0.05, 3);
  const core::TimePoint end = core::TimePoint::max();
  EXPECT_EQ(s.State(end).needed, end);
  EXPECT_EQ(s.Round(end - core::Duration(1), 0).sent, end);
  EXPECT_EQ(s.Round(core::TimePoint{}, 1000).sent.time_since_epoch().count(), 1001 * 6'250'000LL);
  EXPECT_EQ(s.Round(core::TimePoint{}, -5).sent, s.Round(core::TimePoint{}, 0).sent) << "no negative rounds";
  const core::TimePoint early{core::Duration(std::numeric_limits<std::int64_t>::min())};
  EXPECT_EQ(Ns(s.State(early).needed), std::numeric_limits<std::int64_t>::min() + 6'250'000);
}

// A delay line on the schedule: due = sent + delay, and the read of the hop says late or not.
TEST(HopSchedule, ADelayUpToAHopIsInTimeForItsReadALongerOneIsLate) {
  const HopSchedule s(0.05, 3);
  DelayLine<int> line;
  LinkCounters c;
  const core::TimePoint t = s.StepStart(2);
  core::TimePoint due{};
  ASSERT_TRUE(line.Admit(1, 10, s.Round(t, 0).sent, 0.006, &c, &due));
  EXPECT_LE(due, s.Round(t, 0).needed) << "6 ms < h: in time";
  ASSERT_TRUE(line.Admit(2, 20, s.Round(t, 0).sent, 0.0063, &c, &due));
  EXPECT_GT(due, s.Round(t, 0).needed) << "6.3 ms > h: late";
  EXPECT_EQ(line.PopDue(s.Round(t, 0).needed).value_or(-1), 10);
  EXPECT_FALSE(line.PopDue(s.Round(t, 0).needed).has_value());
  EXPECT_EQ(line.PopDue(s.Round(t, 1).needed).value_or(-1), 20)
      << "out at the next read (a round that does not use it)";
}

TEST(RadioCounters, SumAddsCountsAndTakesTheLargestMaximum) {
  std::map<VehicleId, LinkCounters> links;
  links[1] = LinkCounters{5, 4, 1, 0, 0, 2, 1, 0.03, 0.02};
  links[2] = LinkCounters{7, 3, 0, 2, 2, 1, 0, 0.05, 0.05};
  const LinkCounters t = Sum(links);
  EXPECT_EQ(t.received, 12U);
  EXPECT_EQ(t.accepted, 7U);
  EXPECT_EQ(t.dropped_range, 1U);
  EXPECT_EQ(t.dropped_loss, 2U);
  EXPECT_EQ(t.rejected, 2U);
  EXPECT_EQ(t.delayed, 3U);
  EXPECT_EQ(t.late, 1U);
  EXPECT_DOUBLE_EQ(t.delay_sum_s, 0.08);
  EXPECT_DOUBLE_EQ(t.delay_max_s, 0.05);
  EXPECT_NEAR(t.mean_delay_s(), 0.08 / 3.0, 1e-12);
}

}  // namespace
}  // namespace swarmtrack::radio
