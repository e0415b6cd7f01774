// End-to-end checks of the in-process simulator on the paper's scenarios (short runs).

#include "swarmtrack/sim/simulation.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "swarmtrack/scenario/scenario.h"
#include "swarmtrack/sim/metrics.h"
#include "swarmtrack/sim/monte_carlo.h"
#include "swarmtrack/test_support/result.h"
#include "swarmtrack/test_support/support.h"

namespace swarmtrack::sim {
namespace {

scenario::Scenario Load(const std::string& name, const std::vector<scenario::Override>& overrides = {}) {
  const std::string root = test::SourceDir();
  EXPECT_FALSE(root.empty());
  const auto path = std::filesystem::path(root.empty() ? std::string(".") : root) / "scenarios" / "paper" / (name + ".toml");
  const auto loaded = scenario::LoadScenario(path.string(), overrides);
  EXPECT_TRUE(test::Ok(loaded));
  return loaded.ok() ? loaded.value() : scenario::Scenario{};
}

TEST(Simulation, DeterministicForASeedAndDifferentAcrossSeeds) {
  const auto s = Load("tracking-eight", {{"duration_s", "5"}, {"metrics.steady_after_s", "2"}});
  Simulation a(s, 99, true);
  Simulation b(s, 99, true);
  Simulation c(s, 100, true);
  a.RunToEnd();
  b.RunToEnd();
  c.RunToEnd();
  ASSERT_EQ(a.trace().estimate.size(), b.trace().estimate.size());
  for (std::size_t k = 0; k < a.trace().estimate.size(); ++k) {
    for (std::size_t v = 0; v < a.trace().estimate[k].size(); ++v) {
      ASSERT_EQ(a.trace().estimate[k][v], b.trace().estimate[k][v]) << "step " << k << " vehicle " << v;
    }
  }
  EXPECT_NE(a.trace().estimate.back()[0], c.trace().estimate.back()[0]);
}

TEST(Simulation, DynamicTracksTheFigureEightBetterThanStatic) {
  BatchOptions opt;
  opt.runs = 3;
  opt.seed = 5;
  const auto dyn = RunBatch(Load("tracking-eight", {{"duration_s", "30"}}), opt);
  const auto sta = RunBatch(Load("tracking-eight", {{"duration_s", "30"}, {"estimator", "static"}}), opt);
  EXPECT_EQ(dyn.converged_fraction, 1.0) << "seed 5";
  EXPECT_EQ(sta.converged_fraction, 1.0) << "seed 5";
  EXPECT_LT(dyn.rmse_m, 0.5);
  EXPECT_LT(dyn.rmse_m, sta.rmse_m);
}

TEST(Simulation, TwentyPercentLossStillConverges) {
  BatchOptions opt;
  opt.runs = 3;
  opt.seed = 8;
  const auto r = RunBatch(Load("tracking-eight", {{"duration_s", "30"}, {"radio.loss", "0.2"}}), opt);
  EXPECT_EQ(r.converged_fraction, 1.0) << "seed 8";
  EXPECT_GT(r.radio.dropped_loss, 0U);
  const double lost = static_cast<double>(r.radio.dropped_loss) /
                      static_cast<double>(r.radio.dropped_loss + r.radio.delivered);
  EXPECT_NEAR(lost, 0.2, 0.01);
}

TEST(Simulation, RendezvousOnStaticTargetReachesTheCircle) {
  BatchOptions opt;
  opt.runs = 4;
  opt.seed = 3;
  const auto s = Load("rendezvous-static", {{"duration_s", "400"}, {"metrics.steady_after_s", "300"}});
  const auto r = RunBatch(s, opt);
  EXPECT_EQ(r.converged_fraction, 1.0) << "seed 3";
  EXPECT_GT(r.radio.dropped_range, 0U) << "C_r = 30 m in a 200 m area must cut links";
}

TEST(Radio, NeverDeliversBeyondRangeAndCountsPerLink) {
  Radio radio(RadioParams{30.0, 0.0}, 1, 3);
  EXPECT_TRUE(radio.Deliver(Channel::kState, 0, Vec3(0, 0, 10), 1, Vec3(29.9, 0, 10), 1));
  EXPECT_FALSE(radio.Deliver(Channel::kState, 0, Vec3(0, 0, 10), 2, Vec3(30.1, 0, 10), 1));
  const auto links = radio.links();
  EXPECT_EQ(links.at({0, 1}).accepted, 1U);
  EXPECT_EQ(links.at({0, 2}).dropped_range, 1U);
}

TEST(Radio, LossIsSeededAndIndependentOfOrder) {
  constexpr std::uint64_t kSeed = 5;
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  constexpr std::uint64_t kN = 10000;
  auto pattern = [](std::uint64_t seed, Channel channel, VehicleId from, VehicleId to) {
    std::vector<bool> drops(kN + 1, false);
    for (std::uint64_t seq = 1; seq <= kN; ++seq) drops[seq] = LossDrops(seed, channel, from, to, seq, 0.3);
    return drops;
  };
  const std::vector<bool> forward = pattern(kSeed, Channel::kConsensus, 1, 2);
  // The same decisions when asked backwards with other links' questions in between: no hidden
  // stream is consumed, so a process's decisions do not depend on what else it delivered.
  int dropped = 0;
  for (std::uint64_t seq = kN; seq >= 1; --seq) {
    (void)LossDrops(kSeed, Channel::kConsensus, 2, 1, seq, 0.3);
    (void)LossDrops(kSeed, Channel::kState, 1, 2, seq, 0.3);
    const bool d = LossDrops(kSeed, Channel::kConsensus, 1, 2, seq, 0.3);
    ASSERT_EQ(d, forward[seq]) << "sequence " << seq;
    dropped += d ? 1 : 0;
  }
  EXPECT_NEAR(dropped / static_cast<double>(kN), 0.3, 0.02);
  // Another seed, the reverse link and another channel each draw their own decisions: two
  // independent 30 % patterns agree on 0.7^2 + 0.3^2 = 58 % of the packets, identical ones on all.
  auto agreement = [&](const std::vector<bool>& other) {
    std::uint64_t same = 0;
    for (std::uint64_t seq = 1; seq <= kN; ++seq) same += forward[seq] == other[seq] ? 1U : 0U;
    return static_cast<double>(same) / static_cast<double>(kN);
  };
  EXPECT_NEAR(agreement(pattern(kSeed + 1, Channel::kConsensus, 1, 2)), 0.58, 0.03) << "seed ignored";
  EXPECT_NEAR(agreement(pattern(kSeed, Channel::kConsensus, 2, 1)), 0.58, 0.03) << "direction ignored";
  EXPECT_NEAR(agreement(pattern(kSeed, Channel::kState, 1, 2)), 0.58, 0.03) << "channel ignored";
  // The radio decides with the same function: the same packets are lost in the simulator.
  Radio radio(RadioParams{1e6, 0.3, 0.0}, kSeed, 3);
  for (std::uint64_t seq = 1; seq <= 1000; ++seq) {
    ASSERT_EQ(radio.Deliver(Channel::kConsensus, 1, Vec3(0, 0, 10), 2, Vec3(5, 0, 10), seq), !forward[seq])
        << "sequence " << seq;
  }
}

TEST(Radio, LossGrowsWithDistance) {
  // loss_per_m alone: 10 m -> 10 %, 40 m -> 40 %; beyond 1 / loss_per_m everything is lost.
  Radio radio(RadioParams{200.0, 0.0, 0.01}, 3, 4);
  const Vec3 origin(0, 0, 10);
  for (std::uint64_t seq = 1; seq <= 10000; ++seq) {
    radio.Deliver(Channel::kConsensus, 0, origin, 1, Vec3(10, 0, 10), seq);
    radio.Deliver(Channel::kConsensus, 0, origin, 2, Vec3(40, 0, 10), seq);
    radio.Deliver(Channel::kConsensus, 0, origin, 3, Vec3(150, 0, 10), seq);
  }
  const auto links = radio.links();
  EXPECT_NEAR(static_cast<double>(links.at({0, 1}).dropped_loss) / 10000.0, 0.10, 0.015);
  EXPECT_NEAR(static_cast<double>(links.at({0, 2}).dropped_loss) / 10000.0, 0.40, 0.015);
  EXPECT_EQ(links.at({0, 3}).accepted, 0U);
  EXPECT_EQ(links.at({0, 3}).dropped_loss, 10000U);
}

TEST(Metrics, ConvergenceNeedsTheErrorToStayLow) {
  scenario::Scenario s;
  s.dt_s = 1.0;
  s.duration_s = 10.0;
  s.metrics.steady_after_s = 2.0;
  s.metrics.tolerance_m = 1.0;
  ErrorSeries e;
  const double errs[] = {5, 4, 0.5, 3, 0.5, 0.5, 0.4, 0.3, 0.2, 0.1};
  for (int k = 0; k < 10; ++k) {
    e.time_s.push_back(k);
    e.team_error_m.push_back(errs[k]);
    e.squared_error_sum.push_back(errs[k] * errs[k]);
    e.estimating.push_back(1);
    e.max_circle_distance_m.push_back(0.0);
  }
  const auto m = ComputeRunMetrics(s, e);
  EXPECT_TRUE(m.converged);
  EXPECT_DOUBLE_EQ(m.convergence_time_s, 4.0);
}

// The radio delay on the run's clock (sim::Radio with a delay): step k starts at run time k dt and
// each radio hop of it has its own run time (radio::HopSchedule: dt = 0.05 s, 3 rounds, h = 6.25 ms).

core::TimePoint RunTime(double s) { return core::TimePoint{} + core::Seconds(s); }

protocol::VehicleStatePacket State(VehicleId sender, std::uint64_t sequence, const Vec3& position) {
  protocol::VehicleStatePacket s;
  s.header.sender = sender;
  s.header.sequence = sequence;
  s.step = sequence;
  s.position = position;
  return s;
}

TEST(Radio, DelayedStateIsHeardAtTheFirstStateReadItIsDueAndConsensusIsLateAfterItsRoundsRead) {
  RadioParams p;
  p.range_m = 1e6;
  p.delay_s = 0.02;
  Radio air(p, 7, 2);
  ASSERT_TRUE(air.has_delay());
  const radio::HopSchedule hops(0.05, 3);
  const Vec3 rx(10, 0, 10);
  const radio::Hop state = hops.State(RunTime(1.0));
  air.SendState(State(0, 1, Vec3(0, 0, 10)), 1, rx, state);
  EXPECT_FALSE(air.PopState(1, rx, state.needed).has_value()) << "20 ms > h: not at its own step's read";
  EXPECT_FALSE(air.PopState(1, rx, RunTime(1.0199)).has_value()) << "not before send + delay";
  const auto got = air.PopState(1, rx, hops.State(RunTime(1.05)).needed);  // the next step's read
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->header.sequence, 1U);
  EXPECT_FALSE(air.PopState(1, rx, RunTime(1.05625)).has_value());

  protocol::ConsensusPacket c;
  c.header.sender = 0;
  c.header.sequence = 5;
  c.sender_position = Vec3(0, 0, 10);
  EXPECT_FALSE(air.SendConsensus(c, 1, rx, hops.Round(RunTime(1.05), 0)))
      << "due 20 ms after its send, read 6.25 ms after";
  const radio::LinkCounters l = air.links().at({0, 1});
  EXPECT_EQ(l.received, 2U);
  EXPECT_EQ(l.accepted, 1U);
  EXPECT_EQ(l.late, 2U) << "the state heard a step late and the consensus packet";
  EXPECT_EQ(l.delayed, 2U);
  EXPECT_NEAR(l.delay_max_s, 0.02, 1e-9);
  EXPECT_EQ(air.Totals().delivered, 1U);
  EXPECT_EQ(air.Totals().late, 1U);
  EXPECT_EQ(air.Totals().late_states, 1U);
}

TEST(Radio, ADelayWithinItsHopCostsNothing) {
  RadioParams p;
  p.range_m = 1e6;
  p.delay_s = 0.006;  // < h = 6.25 ms
  Radio air(p, 7, 2);
  const radio::HopSchedule hops(0.05, 3);
  const Vec3 rx(10, 0, 10);
  const radio::Hop state = hops.State(RunTime(1.0));
  air.SendState(State(0, 1, Vec3(0, 0, 10)), 1, rx, state);
  EXPECT_FALSE(air.PopState(1, rx, RunTime(1.0059)).has_value()) << "not before send + delay";
  EXPECT_TRUE(air.PopState(1, rx, state.needed).has_value()) << "heard at its own step's read";
  protocol::ConsensusPacket c;
  c.header.sender = 0;
  c.sender_position = Vec3(0, 0, 10);
  for (int r = 0; r < 3; ++r) {
    c.header.sequence = 10 + static_cast<std::uint64_t>(r);
    EXPECT_TRUE(air.SendConsensus(c, 1, rx, hops.Round(RunTime(1.0), r))) << "round " << r;
  }
  EXPECT_EQ(air.Totals().late, 0U);
  EXPECT_EQ(air.Totals().late_states, 0U);
  EXPECT_EQ(air.links().at({0, 1}).delayed, 4U);
}

TEST(Radio, DelayDrawsAreTheTransportReadersStreamsAndFirstInFirstOut) {
  constexpr std::uint64_t kSeed = 9;
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  RadioParams p;
  p.range_m = 1e6;
  p.delay_per_m_s = 1e-3;
  p.delay_jitter_s = 0.2;  // much longer than the 10 ms between sends: later draws are held behind earlier ones
  Radio air(p, kSeed, 3);
  radio::LinkDelays ref(radio::DelayModel{kSeed, 2, 0.0, 1e-3, 0.2}, kStateDelayKind);
  const Vec3 rx(0, 0, 10);
  const Vec3 tx(10, 0, 10);  // 10 m: + 10 ms
  double last_due = 0.0;
  double sum = 0.0;
  for (std::uint64_t k = 0; k < 200; ++k) {
    const double t = 0.01 * static_cast<double>(k);
    air.SendState(State(1, k + 1, tx), 2, rx, radio::Hop{RunTime(t), RunTime(t)});
    last_due = std::max(last_due, t + ref.Draw(1, 10.0));
    sum += last_due - t;
  }
  const radio::LinkCounters l = air.links().at({1, 2});
  EXPECT_NEAR(l.delay_sum_s, sum, 1e-6) << "the applied delays are the reader's draws, held first in first out";
  std::uint64_t expected = 1;
  for (double t = 0.0; t < 10.0; t += 0.05) {
    while (const auto s = air.PopState(2, rx, RunTime(t))) ASSERT_EQ(s->header.sequence, expected++) << "overtaken";
  }
  EXPECT_EQ(expected, 201U);
}

double Rmse(const Simulation& sim) { return ComputeRunMetrics(sim.scenario(), sim.errors()).rmse_m; }

/// Two runs' estimates are equal, step by step (NaN where neither has one).
void ExpectSameEstimates(const Simulation& a, const Simulation& b) {
  ASSERT_EQ(a.trace().estimate.size(), b.trace().estimate.size());
  for (std::size_t k = 0; k < a.trace().estimate.size(); ++k) {
    for (std::size_t v = 0; v < a.trace().estimate[k].size(); ++v) {
      const Vec2& x = a.trace().estimate[k][v];
      const Vec2& y = b.trace().estimate[k][v];
      ASSERT_TRUE((x.array().isNaN() && y.array().isNaN()).all() || x == y) << "step " << k << " vehicle " << v;
    }
  }
}

/// Consensus packets the estimators used over the run.
std::uint64_t UsedConsensus(const Simulation& sim) {
  std::uint64_t n = 0;
  for (int i = 0; i < sim.scenario().vehicles; ++i) n += sim.estimator(static_cast<std::size_t>(i)).counters().accepted;
  return n;
}

const std::vector<scenario::Override> kShort{{"duration_s", "20"}, {"metrics.steady_after_s", "5"}};

std::vector<scenario::Override> WithDelay(double base_s, double jitter_s) {
  std::vector<scenario::Override> o = kShort;
  o.push_back({"radio.delay_s", std::to_string(base_s)});
  if (jitter_s > 0.0) o.push_back({"radio.delay_jitter_s", std::to_string(jitter_s)});
  return o;
}

// Within its hop (h = 0.5 dt / 4 = 6.25 ms) a delay changes no estimate: every packet is due by the
// read of its hop, even with a jitter that reorders the senders' arrivals.
TEST(Simulation, RadioDelayWithinAHopChangesNothing) {
  constexpr std::uint64_t kSeed = 4;
  SCOPED_TRACE("run seed " + std::to_string(kSeed));
  const auto s = Load("tracking-eight", kShort);
  const auto sd = Load("tracking-eight", WithDelay(0.003, 0.003));
  ASSERT_LT(0.006, std::chrono::duration<double>(HopScheduleOf(sd).hop()).count());
  Simulation ref(s, kSeed, true);
  Simulation a(sd, kSeed, true);
  ref.RunToEnd();
  a.RunToEnd();
  ExpectSameEstimates(ref, a);
  const LinkCounters t = a.radio().Totals();
  EXPECT_EQ(t.late, 0U);
  EXPECT_EQ(t.late_states, 0U);
  EXPECT_EQ(t.delivered, ref.radio().Totals().delivered);
  EXPECT_EQ(UsedConsensus(a), UsedConsensus(ref));
  radio::LinkCounters all;
  for (const auto& [link, c] : a.radio().links()) all.Add(c);
  EXPECT_GT(all.delayed, 0U);
}

// Longer than a hop, a delay costs rounds: a jitter across h makes some packets late (counted, not
// used) and leaves others in time; seeded, so the same run twice is the same.
TEST(Simulation, RadioDelayBeyondAHopLosesRoundsCountedAndSeeded) {
  constexpr std::uint64_t kSeed = 4;
  SCOPED_TRACE("run seed " + std::to_string(kSeed));
  const auto s = Load("tracking-eight", kShort);
  const auto sd = Load("tracking-eight", WithDelay(0.004, 0.005));  // U[4, 9) ms around h = 6.25 ms
  Simulation ref(s, kSeed, true);
  Simulation a(sd, kSeed, true);
  Simulation b(sd, kSeed, true);
  ref.RunToEnd();
  a.RunToEnd();
  b.RunToEnd();
  ExpectSameEstimates(a, b);
  const LinkCounters t = a.radio().Totals();
  EXPECT_GT(t.late, 0U) << "some consensus packets are due after their round's read";
  EXPECT_GT(t.late_states, 0U) << "some states are heard a step late";
  const std::uint64_t used = UsedConsensus(a);
  EXPECT_GT(used, UsedConsensus(ref) / 4) << "a delay <= h (45 % of the draws) costs nothing";
  EXPECT_LT(used, UsedConsensus(ref));

  // All of them late: a constant delay in (h, 2 h] makes every consensus packet miss its round, and
  // every state its step's read.
  const auto sl = Load("tracking-eight", WithDelay(0.007, 0.0));
  Simulation c(sl, kSeed, true);
  c.RunToEnd();
  const LinkCounters tc = c.radio().Totals();
  EXPECT_GT(tc.late, 0U);
  EXPECT_EQ(UsedConsensus(c), 0U);
  const std::uint64_t n = static_cast<std::uint64_t>(sl.vehicles);
  EXPECT_EQ(tc.late_states, c.step() * n * (n - 1)) << "every state offered to every link";
  EXPECT_GT(Rmse(c), Rmse(ref)) << "without its consensus a vehicle tracks worse";
}

}  // namespace
}  // namespace swarmtrack::sim
