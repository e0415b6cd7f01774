// End-to-end checks of the in-process simulator on the paper's scenarios (short runs).

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "swarmtrack/scenario/scenario.h"
#include "swarmtrack/sim/metrics.h"
#include "swarmtrack/sim/monte_carlo.h"
#include "swarmtrack/sim/simulation.h"
#include "swarmtrack/test_support/support.h"

namespace swarmtrack::sim {
namespace {

scenario::Scenario Load(const std::string& name, const std::vector<scenario::Override>& overrides = {}) {
  const std::string root = test::SourceDir();
  EXPECT_FALSE(root.empty());
  scenario::Scenario s;
  std::vector<std::string> errors;
  const auto path = std::filesystem::path(root.empty() ? std::string(".") : root) / "scenarios" / "paper" / (name + ".toml");
  EXPECT_TRUE(scenario::LoadScenario(path.string(), overrides, &s, &errors)) << (errors.empty() ? "" : errors[0]);
  return s;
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

}  // namespace
}  // namespace swarmtrack::sim
