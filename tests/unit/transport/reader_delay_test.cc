// The reader pipeline's emulated radio delay (and distance-dependent loss) on the in-process backend:
// held until due, first in first out per link, counted per link, reproducible for a seed, Wait() wakes
// when a held sample becomes due. Time is measured with steady_clock around the calls; nothing here
// sleeps to synchronise. The delay line is generic (transport.h), so this holds for every vendor.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <thread>
#include <vector>

#include "samples.h"
#include "swarmtrack/radio/hop_schedule.h"
#include "swarmtrack/transport/transport.h"

namespace swarmtrack::transport {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr Qos kKeepAll{Reliability::kReliable, Durability::kVolatile, History::kKeepAll, 0};

std::unique_ptr<Transport> Make(std::uint32_t domain, std::optional<RadioEmulation> radio = std::nullopt) {
  TransportOptions o;
  o.domain_id = domain;
  o.partition = "delay-test";
  o.radio = radio;
  auto t = MakeTransport(Vendor::kInProcess, o);
  EXPECT_TRUE(t.ok());
  return std::move(t).value();
}

template <typename T>
std::unique_ptr<Writer<T>> W(Transport& t) {
  EndpointOptions o;
  o.qos = kKeepAll;
  return std::move(t.CreateWriter<T>(o)).value();
}
template <typename T>
std::unique_ptr<Reader<T>> R(Transport& t) {
  EndpointOptions o;
  o.qos = kKeepAll;
  return std::move(t.CreateReader<T>(o)).value();
}

ConsensusPacket From(VehicleId sender, std::uint64_t index, Vec3 position = Vec3(10, 0, 0)) {
  ConsensusPacket m = testing::MakeConsensus(sender, index);
  m.sender_position = position;
  return m;
}

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// A delay no test outlasts: "nothing before the due time" is then checked without racing the host
// (on a slow, loaded host a 0.3 s delay may be over before the test looks).
constexpr double kNeverDue = 3600.0;

// Spins (no sleep) until the pump moved `n` samples from the vendor into the delay line.
template <typename T>
bool WaitHeld(Reader<T>& r, std::size_t n) {
  const auto deadline = Clock::now() + 10s;
  while (r.Held() < n && Clock::now() < deadline) std::this_thread::yield();
  return r.Held() == n;
}

TEST(ReaderDelay, HeldUntilDueThenValidatedAndCounted) {
  auto t = Make(120);
  auto w = W<ConsensusPacket>(*t);
  auto held = R<ConsensusPacket>(*t);
  auto r = R<ConsensusPacket>(*t);
  held->SetDelay(DelayModel{1, 0, kNeverDue, 0.0, 0.0});
  int held_validated = 0;
  held->SetValidator([&](const ConsensusPacket&, std::string*) { return ++held_validated > 0; });
  constexpr double kDelay = 0.3;
  r->SetDelay(DelayModel{1, 0, kDelay, 0.0, 0.0});
  int validated = 0;
  r->SetValidator([&](const ConsensusPacket&, std::string*) { return ++validated > 0; });
  const auto t0 = Clock::now();
  ASSERT_TRUE(w->Write(From(1, 1)).ok());
  // Before the due time the sample is held: not handed over, and the application's validator has
  // not seen it yet.
  ASSERT_TRUE(WaitHeld(*held, 1)) << "the pump never took the sample from the vendor";
  EXPECT_TRUE(held->Take().value().empty()) << "handed over before its due time";
  EXPECT_EQ(held_validated, 0);
  EXPECT_EQ(held->Total().accepted, 0U);
  EXPECT_EQ(held->Held(), 1U);
  std::vector<ConsensusPacket> got;
  const auto deadline = t0 + 5s;
  while (got.empty() && Clock::now() < deadline) {
    for (auto& m : r->WaitTake(5s).value()) got.push_back(m);
  }
  const auto t1 = Clock::now();
  ASSERT_EQ(got.size(), 1U) << "the held sample never came out";
  EXPECT_GE(Seconds(t1 - t0), kDelay) << "delivered before its due time";
  EXPECT_EQ(validated, 1);
  EXPECT_EQ(r->Held(), 0U);
  const LinkCounters c = r->Counters().at(1);
  EXPECT_EQ(c.received, 1U);
  EXPECT_EQ(c.accepted, 1U);
  EXPECT_EQ(c.delayed, 1U);
  EXPECT_NEAR(c.delay_max_s, kDelay, 1e-8);
  EXPECT_NEAR(c.mean_delay_s(), kDelay, 1e-8);
  EXPECT_NEAR(r->Total().delay_sum_s, kDelay, 1e-8);
}

TEST(ReaderDelay, WaitWakesWhenAHeldSampleBecomesDue) {
  auto t = Make(121);
  auto w = W<ConsensusPacket>(*t);
  auto held = R<ConsensusPacket>(*t);
  auto r = R<ConsensusPacket>(*t);
  held->SetDelay(DelayModel{2, 0, kNeverDue, 0.0, 0.0});
  constexpr double kDelay = 0.2;
  r->SetDelay(DelayModel{2, 0, kDelay, 0.0, 0.0});
  const auto t0 = Clock::now();
  ASSERT_TRUE(w->Write(From(1, 1)).ok());
  // A wait that ends before the due time times out: the sample is held, not available.
  ASSERT_TRUE(WaitHeld(*held, 1)) << "the pump never took the sample from the vendor";
  const auto t_wait = Clock::now();
  EXPECT_FALSE(held->Wait(50ms).value()) << "Wait reported data before any sample was due";
  EXPECT_GE(Clock::now() - t_wait, 50ms);
  // A long wait returns at the due time: the sample is there, not earlier than due, and well before
  // the timeout (woken by the due time, not by the timeout).
  ASSERT_TRUE(r->Wait(10s).value());
  const auto t1 = Clock::now();
  auto got = r->Take().value();
  ASSERT_EQ(got.size(), 1U);
  EXPECT_GE(Seconds(t1 - t0), kDelay);
  EXPECT_LT(Seconds(t1 - t0), 5.0) << "Wait did not wake at the due time";

  // Written by another thread while the reader is (probably) already waiting: the vendor's data
  // signal wakes the wait, the sample is held, and the wait wakes again at its due time.
  std::atomic<std::int64_t> written_ns{0};
  std::thread writer([&] {
    written_ns = Clock::now().time_since_epoch().count();
    EXPECT_TRUE(w->Write(From(2, 2)).ok());
  });
  std::vector<ConsensusPacket> late;
  const auto deadline = Clock::now() + 10s;
  while (late.empty() && Clock::now() < deadline) {
    for (auto& m : r->WaitTake(10s).value()) late.push_back(m);
  }
  const auto t2 = Clock::now();
  writer.join();
  ASSERT_EQ(late.size(), 1U);
  const Clock::time_point written{Clock::duration(written_ns.load())};
  EXPECT_GE(Seconds(t2 - written), kDelay) << "delivered before its due time";
  EXPECT_LT(Seconds(t2 - written), 5.0);
}

// Per link: jitter draws of Rng::Stream(seed, kRadioDelay, {sender, receiver, kind}), first in first
// out. Every sample is queued in the vendor before the delay (and so the pump) starts: they arrive in
// one drain (one arrival time), so the applied delays are exactly the running maxima of the drawn ones,
// whatever the machine's speed.
struct LinkRun {
  std::vector<std::pair<VehicleId, std::uint64_t>> order;  // (sender, sequence) as delivered
  std::map<VehicleId, LinkCounters> counters;
};
LinkRun RunLinks(std::uint32_t domain, std::uint64_t seed, double base_s, double jitter_s, int per_link) {
  auto t = Make(domain);
  auto w = W<ConsensusPacket>(*t);
  auto r = R<ConsensusPacket>(*t);
  for (int i = 0; i < per_link; ++i) {
    for (VehicleId s : {1U, 2U, 3U}) EXPECT_TRUE(w->Write(From(s, static_cast<std::uint64_t>(i))).ok());
  }
  r->SetDelay(DelayModel{seed, 7, base_s, 0.0, jitter_s});
  LinkRun run;
  const auto deadline = Clock::now() + 10s;
  while (run.order.size() < static_cast<std::size_t>(3 * per_link) && Clock::now() < deadline) {
    for (auto& m : r->WaitTake(10s).value()) run.order.emplace_back(m.header.sender, m.header.sequence);
  }
  run.counters = r->Counters();
  return run;
}

TEST(ReaderDelay, JitterIsSeededPerLinkFifoPerLinkAndReproducible) {
  constexpr std::uint64_t kSeed = 20261214;
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  constexpr double kBase = 0.05;
  constexpr double kJitter = 0.1;
  constexpr int kPerLink = 20;
  const LinkRun a = RunLinks(122, kSeed, kBase, kJitter, kPerLink);
  ASSERT_EQ(a.order.size(), 3U * kPerLink);
  // First in first out per link.
  std::map<VehicleId, std::uint64_t> last;
  for (const auto& [sender, seq] : a.order) {
    if (last.count(sender)) {
      EXPECT_GT(seq, last[sender]) << "link " << sender << " reordered";
    }
    last[sender] = seq;
  }
  // The applied delays are the running maxima of base + U[0, jitter) from the link's own stream.
  for (VehicleId s : {1U, 2U, 3U}) {
    Rng rng = Rng::Stream(kSeed, StreamPurpose::kRadioDelay,
                          {s, 7, static_cast<std::uint64_t>(MessageTraits<ConsensusPacket>::kKind)});
    double running = 0.0;
    double sum = 0.0;
    for (int i = 0; i < kPerLink; ++i) {
      running = std::max(running, kBase + rng.Uniform() * kJitter);
      sum += running;
    }
    const LinkCounters& c = a.counters.at(s);
    EXPECT_EQ(c.received, static_cast<std::uint64_t>(kPerLink));
    EXPECT_EQ(c.accepted, static_cast<std::uint64_t>(kPerLink));
    EXPECT_EQ(c.delayed, static_cast<std::uint64_t>(kPerLink));
    EXPECT_NEAR(c.delay_max_s, running, 1e-8) << "link " << s;
    EXPECT_NEAR(c.delay_sum_s, sum, 1e-6) << "link " << s;
    EXPECT_GE(c.mean_delay_s(), kBase);
    EXPECT_LT(c.delay_max_s, kBase + kJitter);
  }
  // The same seed gives the same delays and the same delivery order; another seed does not.
  const LinkRun b = RunLinks(123, kSeed, kBase, kJitter, kPerLink);
  EXPECT_EQ(a.order, b.order);
  for (VehicleId s : {1U, 2U, 3U}) EXPECT_DOUBLE_EQ(a.counters.at(s).delay_sum_s, b.counters.at(s).delay_sum_s);
  const LinkRun c = RunLinks(124, kSeed + 1, kBase, kJitter, kPerLink);
  EXPECT_NE(a.counters.at(1).delay_sum_s, c.counters.at(1).delay_sum_s);
}

TEST(ReaderDelay, DistanceDependentDelayAndOwnVehicleUndelayed) {
  // Transport-level emulation (what the services use): the own position is learnt from the own
  // vehicle's state, whose samples are not delayed; others are delayed by per_m * distance.
  RadioEmulation radio;
  radio.receiver = 0;
  radio.seed = 5;
  radio.delay_per_m_s = 1e-3;  // 1 ms per metre
  auto t = Make(125, radio);
  auto w = W<VehicleStatePacket>(*t);
  auto r = R<VehicleStatePacket>(*t);
  auto own = testing::MakeVehicleState(0, 1);
  own.position = Vec3(0, 0, 0);
  const auto t_own = Clock::now();
  ASSERT_TRUE(w->Write(own).ok());
  auto first = r->WaitTake(10s).value();
  ASSERT_EQ(first.size(), 1U);
  EXPECT_LT(Seconds(Clock::now() - t_own), 5.0);
  EXPECT_EQ(r->Counters().at(0).delayed, 0U) << "the own vehicle's sample crossed no radio: not delayed";
  auto near = testing::MakeVehicleState(1, 2);
  near.position = Vec3(30, 40, 0);  // 50 m: 50 ms
  auto far = testing::MakeVehicleState(2, 3);
  far.position = Vec3(0, 0, 250);  // 250 m: 250 ms
  const auto t0 = Clock::now();
  ASSERT_TRUE(w->Write(near).ok());
  ASSERT_TRUE(w->Write(far).ok());
  std::vector<std::pair<VehicleId, double>> arrivals;  // sender, seconds after t0
  const auto deadline = t0 + 10s;
  while (arrivals.size() < 2 && Clock::now() < deadline) {
    for (auto& m : r->WaitTake(10s).value()) arrivals.emplace_back(m.header.sender, Seconds(Clock::now() - t0));
  }
  ASSERT_EQ(arrivals.size(), 2U);
  EXPECT_EQ(arrivals[0].first, 1U) << "the nearer sender's sample is due first";
  EXPECT_GE(arrivals[0].second, 0.050);
  EXPECT_GE(arrivals[1].second, 0.250);
  const auto c = r->Counters();
  EXPECT_EQ(c.at(0).delayed, 0U);
  EXPECT_NEAR(c.at(1).delay_max_s, 0.050, 1e-8);
  EXPECT_NEAR(c.at(2).delay_max_s, 0.250, 1e-8);
  // Topics that do not cross the radio get no delay from the transport-level emulation.
  auto wo = W<ObservationPacket>(*t);
  auto ro = R<ObservationPacket>(*t);
  ASSERT_TRUE(wo->Write(testing::MakeObservation(4, 1)).ok());
  EXPECT_EQ(ro->Take().value().size(), 1U);
  EXPECT_EQ(ro->Counters().at(4).delayed, 0U);
}

double LossRateAt(std::uint32_t domain, std::uint64_t seed, double distance_m, int n) {
  auto t = Make(domain);
  auto w = W<ConsensusPacket>(*t);
  auto r = R<ConsensusPacket>(*t);
  r->SetRadioRange(std::make_shared<RadioRange>(1e6, Vec3(0, 0, 0)));
  r->SetLoss(LossModel<ConsensusPacket>{seed, 0, 0.1, {}, {}, 0});
  r->SetLossPerMetre(0.004);  // + 0.4 % per metre
  for (int i = 0; i < n; ++i) EXPECT_TRUE(w->Write(From(1, static_cast<std::uint64_t>(i), Vec3(distance_m, 0, 0))).ok());
  const auto got = r->Take().value();
  const LinkCounters c = r->Counters().at(1);
  EXPECT_EQ(c.accepted + c.dropped_loss, static_cast<std::uint64_t>(n));
  EXPECT_EQ(got.size(), c.accepted);
  return static_cast<double>(c.dropped_loss) / static_cast<double>(n);
}

TEST(ReaderDelay, LossPerMetreAddsToTheBaseLossAndClamps) {
  constexpr std::uint64_t kSeed = 77;
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  EXPECT_NEAR(LossRateAt(126, kSeed, 0.0, 4000), 0.1, 0.02);
  EXPECT_NEAR(LossRateAt(127, kSeed, 100.0, 4000), 0.5, 0.03);
  EXPECT_EQ(LossRateAt(128, kSeed, 500.0, 500), 1.0);  // 0.1 + 2.0: clamped to 1
}

TEST(ReaderDelay, HeldSamplesAreBoundedAgainstAFlood) {
  auto t = Make(129);
  auto w = W<StepDonePacket>(*t);
  auto r = R<StepDonePacket>(*t);
  const std::size_t n = Reader<StepDonePacket>::kMaxHeld + 100;
  for (std::size_t i = 0; i < n; ++i) ASSERT_TRUE(w->Write(testing::MakeStepDone(1, i)).ok());
  r->SetDelay(DelayModel{3, 0, 10.0, 0.0, 0.0});  // nothing becomes due during the test
  // The pump drains the vendor asynchronously: spin (no sleep) until it counted every sample.
  const auto deadline = Clock::now() + 20s;
  while (r->Total().received < n && Clock::now() < deadline) std::this_thread::yield();
  const LinkCounters c = r->Counters().at(1);
  EXPECT_EQ(c.received, n);
  EXPECT_EQ(r->Held(), Reader<StepDonePacket>::kMaxHeld);
  EXPECT_EQ(c.dropped_loss, 100U) << "the overflow is a loss";
  EXPECT_EQ(c.delayed, Reader<StepDonePacket>::kMaxHeld);
  EXPECT_TRUE(r->Take().value().empty());
}

// Lockstep (RadioEmulation::run_time): the delay is measured on the Transport's RunClock from the
// samples' send stamps, so it costs no wall time; what the delay makes due after its own step is told
// to the late hook (nothing waits for it) and comes out once the clock has reached send + delay.
TEST(ReaderDelay, OnTheRunClockDueBySendStampPlusDelayAndToldLate) {
  RadioEmulation radio;
  radio.receiver = 0;
  radio.seed = 5;
  radio.delay_s = 0.02;
  radio.run_time = true;
  auto t = Make(131, radio);
  auto w = W<ConsensusPacket>(*t);
  auto r = R<ConsensusPacket>(*t);
  std::vector<std::uint64_t> late;
  r->SetLateHook([&](const ConsensusPacket& p) { late.push_back(p.header.sequence); });
  const std::int64_t step_ns = 50'000'000;  // dt = 0.05 s
  t->run_clock()->Set(0);
  for (std::uint64_t i = 1; i <= 3; ++i) {
    ConsensusPacket p = From(1, i);
    p.header.stamp_ns = 0;  // sent at step 0
    ASSERT_TRUE(w->Write(p).ok());
  }
  ASSERT_TRUE(r->WaitFor(3, 10s).value());
  EXPECT_TRUE(r->Take().value().empty()) << "due at 0.02 s of run time, the clock reads 0";
  EXPECT_EQ(late, (std::vector<std::uint64_t>{1001, 1002, 1003})) << "each told late once, at arrival";
  EXPECT_EQ(r->Held(), 3U);
  t->run_clock()->Set(step_ns - 1);  // just before step 1: still due (0.02 s < 0.05 s)
  const auto got = r->Take().value();
  ASSERT_EQ(got.size(), 3U);
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].header.sequence, 1001 + i) << "first in first out";
  const LinkCounters c = r->Counters().at(1);
  EXPECT_EQ(c.delayed, 3U);
  EXPECT_NEAR(c.delay_max_s, 0.02, 1e-9);
  EXPECT_EQ(c.accepted, 3U);

  // Sent at step 1 with the clock still at step 0 (a faster sender): not late if not delayed past
  // its own stamp, i.e. the own vehicle's packets (no delay) are due at their stamp, not before.
  ConsensusPacket own = From(0, 9);
  own.header.stamp_ns = step_ns;
  ASSERT_TRUE(w->Write(own).ok());
  ASSERT_TRUE(r->WaitFor(1, 10s).value());
  EXPECT_TRUE(r->Take().value().empty()) << "the run clock has not reached its step";
  EXPECT_EQ(late.size(), 3U) << "the own packet is not delayed, so not late";
  t->run_clock()->Set(step_ns);
  EXPECT_EQ(r->Take().value().size(), 1U);
}

// With a hop schedule (radio::HopSchedule, as the lockstep estimator sets it) the delay counts from
// each sample's hop and it is late only if due after the read of that hop, so a delay within a hop
// (h = 6.25 ms at dt = 0.05 s, 3 rounds) costs nothing and a longer one is told late and counted.
TEST(ReaderDelay, OnTheRunClockWithAHopScheduleLateOnlyAfterItsHopsRead) {
  const radio::HopSchedule hops(0.05, 3);
  RadioEmulation emulation;
  emulation.receiver = 0;
  emulation.seed = 5;
  emulation.delay_s = 0.006;         // < h
  emulation.delay_jitter_s = 0.001;  // U[6, 7) ms: in time or late by the draw
  emulation.run_time = true;
  auto t = Make(132, emulation);
  auto w = W<ConsensusPacket>(*t);
  auto r = R<ConsensusPacket>(*t);
  std::vector<std::uint64_t> late;
  r->SetLateHook([&](const ConsensusPacket& p) { late.push_back(p.header.sequence); });
  // The packet's `round` field is its round within the step here (one exchange of 3 rounds).
  r->SetHopSchedule([&](const ConsensusPacket& p) {
    return hops.Round(core::TimePoint{std::chrono::nanoseconds(p.header.stamp_ns)}, p.round);
  });
  radio::LinkDelays draws(radio::DelayModel{5, 0, 0.006, 0.0, 0.001}, radio::kConsensusKind);
  const core::TimePoint step{std::chrono::nanoseconds(50'000'000)};
  constexpr int kPackets = 30;
  std::vector<std::uint64_t> expect_late;
  core::TimePoint last_due{};
  for (int i = 0; i < kPackets; ++i) {
    ConsensusPacket p = From(1, static_cast<std::uint64_t>(i));
    p.header.stamp_ns = step.time_since_epoch().count();
    p.round = static_cast<std::uint8_t>(i % 3);
    const radio::Hop hop = hops.Round(step, p.round);
    last_due = std::max(last_due, hop.sent + core::Seconds(draws.Draw(1, kNaN)));  // first in first out
    if (last_due > hop.needed) expect_late.push_back(p.header.sequence);
    ASSERT_TRUE(w->Write(p).ok());
  }
  t->run_clock()->Set(step.time_since_epoch().count());
  ASSERT_TRUE(r->WaitFor(kPackets, 10s).value());
  EXPECT_TRUE(r->Take().value().empty()) << "nothing is due at the step's start";
  EXPECT_EQ(late, expect_late) << "told late exactly when due after its round's read";
  EXPECT_FALSE(expect_late.empty()) << "the jitter crosses h: pick another seed";
  EXPECT_LT(expect_late.size(), static_cast<std::size_t>(kPackets)) << "the jitter crosses h: pick another seed";
  EXPECT_EQ(r->Counters().at(1).late, expect_late.size());
  t->run_clock()->Set(hops.State(step).needed.time_since_epoch().count());
  EXPECT_TRUE(r->Take().value().empty()) << "round 0 is sent at the states' read: nothing due yet";
  t->run_clock()->Set(100'000'000);
  EXPECT_EQ(r->Take().value().size(), static_cast<std::size_t>(kPackets)) << "all out by the next step";
}

}  // namespace
}  // namespace swarmtrack::transport
