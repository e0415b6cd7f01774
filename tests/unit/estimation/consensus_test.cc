// The distributed WLS of §3.2: exact on a connected graph, and (ratio consensus) unaffected by
// independent packet loss, which makes plain Metropolis weights drift.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <vector>

#include "swarmtrack/core/random.h"
#include "swarmtrack/estimation/consensus.h"
#include "swarmtrack/estimation/information.h"

namespace swarmtrack::estimation {
namespace {

struct Network {
  std::vector<Vec2> positions;
  std::vector<std::vector<int>> neighbours;
  std::vector<FixedInformation<2>> measurements;
  Vec2 wls = Vec2::Zero();
};

bool Connected(const Network& net) {
  std::vector<bool> seen(net.positions.size(), false);
  std::vector<int> stack{0};
  seen[0] = true;
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    for (int j : net.neighbours[static_cast<std::size_t>(i)]) {
      if (!seen[static_cast<std::size_t>(j)]) {
        seen[static_cast<std::size_t>(j)] = true;
        stack.push_back(j);
      }
    }
  }
  return std::all_of(seen.begin(), seen.end(), [](bool b) { return b; });
}

// A random connected geometric graph with random anisotropic measurements.
Network MakeNetwork(int n, double range, Rng& rng) {
  for (;;) {
    Network net;
    for (int i = 0; i < n; ++i) net.positions.emplace_back(rng.Uniform(0, 100), rng.Uniform(0, 100));
    net.neighbours.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        if (i != j && (net.positions[static_cast<std::size_t>(i)] - net.positions[static_cast<std::size_t>(j)]).norm() < range) {
          net.neighbours[static_cast<std::size_t>(i)].push_back(j);
        }
      }
    }
    if (!Connected(net)) continue;
    Mat2 sum_i = Mat2::Zero();
    Vec2 sum_q = Vec2::Zero();
    for (int i = 0; i < n; ++i) {
      FixedInformation<2> m;
      const double a = rng.Uniform(0, kPi);
      const Vec2 u(std::cos(a), std::sin(a));
      const Vec2 v(-u.y(), u.x());
      m.matrix = u * u.transpose() / std::pow(rng.Uniform(0.1, 1.0), 2) + v * v.transpose() / std::pow(rng.Uniform(0.5, 3.0), 2);
      m.vector = m.matrix * Vec2(rng.Normal(10.0, 2.0), rng.Normal(-5.0, 2.0));
      sum_i += m.matrix;
      sum_q += m.vector;
      net.measurements.push_back(m);
    }
    net.wls = sum_i.ldlt().solve(sum_q);
    return net;
  }
}

// Runs `rounds` rounds with independent loss `loss` per directed packet; returns each node's
// WLS estimate.
std::vector<Vec2> RunConsensus(const Network& net, ConsensusScheme scheme, int rounds, double loss, Rng& rng,
                      bool reverse_inbox = false) {
  const auto n = net.positions.size();
  std::vector<ConsensusNode> nodes;
  for (std::size_t i = 0; i < n; ++i) {
    nodes.emplace_back(static_cast<VehicleId>(i), scheme);
    Eigen::VectorXd v(5);
    net.measurements[i].PackInto(v);
    nodes.back().Start(7, protocol::Exchange::kMeasurementWls, v, static_cast<std::uint16_t>(net.neighbours[i].size()));
  }
  std::vector<protocol::ConsensusPacket> out(n);
  for (int r = 0; r < rounds; ++r) {
    for (std::size_t i = 0; i < n; ++i) {
      out[i].header.sender = static_cast<VehicleId>(i);
      nodes[i].Emit(&out[i]);
    }
    for (std::size_t i = 0; i < n; ++i) {
      std::vector<protocol::ConsensusPacket> inbox;
      for (int j : net.neighbours[i]) {
        if (!rng.Bernoulli(loss)) inbox.push_back(out[static_cast<std::size_t>(j)]);
      }
      if (reverse_inbox) std::reverse(inbox.begin(), inbox.end());
      nodes[i].Absorb(inbox);
    }
  }
  std::vector<Vec2> estimates;
  for (auto& node : nodes) {
    const auto m = ToMoments<2>(FixedInformation<2>::Unpack(node.Average()));
    estimates.push_back(m ? Vec2(m->mean) : Vec2::Constant(kNaN));
  }
  return estimates;
}

class ConsensusSchemes : public ::testing::TestWithParam<ConsensusScheme> {};

TEST_P(ConsensusSchemes, ConvergesToCentralizedWlsOnConnectedGraph) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    Rng rng(seed);
    const Network net = MakeNetwork(12, 60.0, rng);
    const auto est = RunConsensus(net, GetParam(), 250, 0.0, rng);
    for (std::size_t i = 0; i < est.size(); ++i) {
      ASSERT_LT((est[i] - net.wls).norm(), 1e-7) << "seed " << seed << " node " << i;
    }
  }
}

TEST_P(ConsensusSchemes, OneRoundOnCompleteGraphIsExact) {
  Rng rng(3);
  const Network net = MakeNetwork(6, 1000.0, rng);
  const auto est = RunConsensus(net, GetParam(), 1, 0.0, rng);
  for (const auto& e : est) EXPECT_LT((e - net.wls).norm(), 1e-9);
}

TEST_P(ConsensusSchemes, ResultDoesNotDependOnArrivalOrder) {
  Rng a(11);
  Rng b(11);
  const Network net = MakeNetwork(9, 40.0, a);
  MakeNetwork(9, 40.0, b);
  const auto forward = RunConsensus(net, GetParam(), 5, 0.0, a, false);
  const auto reversed = RunConsensus(net, GetParam(), 5, 0.0, b, true);
  for (std::size_t i = 0; i < forward.size(); ++i) EXPECT_EQ(forward[i], reversed[i]) << "node " << i;
}

INSTANTIATE_TEST_SUITE_P(Schemes, ConsensusSchemes,
                         ::testing::Values(ConsensusScheme::kRatio, ConsensusScheme::kMetropolis));

TEST(RatioConsensus, StaysExactUnderThirtyPercentLoss) {
  double mean_error_x = 0.0;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    Rng rng(seed);
    const Network net = MakeNetwork(10, 60.0, rng);
    const auto est = RunConsensus(net, ConsensusScheme::kRatio, 250, 0.3, rng);
    for (std::size_t i = 0; i < est.size(); ++i) {
      ASSERT_LT((est[i] - net.wls).norm(), 1e-6) << "seed " << seed << " node " << i;
      mean_error_x += est[i].x() - net.wls.x();
    }
  }
  EXPECT_LT(std::abs(mean_error_x) / 300.0, 1e-7);
}

TEST(MetropolisConsensus, DriftsUnderThirtyPercentLoss) {
  // The reason the default scheme is ratio consensus: with asymmetric losses the Metropolis
  // iteration still reaches agreement, but on a random point instead of the WLS.
  int drifted = 0;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    Rng rng(seed);
    const Network net = MakeNetwork(10, 60.0, rng);
    const auto est = RunConsensus(net, ConsensusScheme::kMetropolis, 250, 0.3, rng);
    if ((est[0] - net.wls).norm() > 1e-3) ++drifted;
  }
  EXPECT_GE(drifted, 25);
}

TEST(ConsensusNode, IgnoresOtherEpochsDuplicatesAndMalformedPackets) {
  ConsensusNode node(0, ConsensusScheme::kRatio);
  Eigen::VectorXd v(5);
  v << 1, 0, 1, 2, 3;
  node.Start(4, protocol::Exchange::kMeasurementWls, v, 1);
  protocol::ConsensusPacket mine;
  node.Emit(&mine);

  ConsensusNode peer(1, ConsensusScheme::kRatio);
  peer.Start(4, protocol::Exchange::kMeasurementWls, v * 2.0, 1);
  protocol::ConsensusPacket good;
  good.header.sender = 1;
  peer.Emit(&good);

  protocol::ConsensusPacket old_step = good;
  old_step.step = 3;
  protocol::ConsensusPacket wrong_size = good;
  wrong_size.mass_size = 4;
  protocol::ConsensusPacket own = mine;
  own.header.sender = 0;
  std::vector<protocol::ConsensusPacket> inbox{good, good, old_step, wrong_size, own};
  node.Absorb(inbox);
  EXPECT_EQ(node.counters().accepted, 1U);
  EXPECT_EQ(node.counters().stale_round, 1U);
  EXPECT_EQ(node.counters().other_epoch, 1U);
  EXPECT_EQ(node.counters().malformed, 1U);
  EXPECT_EQ(node.counters().own, 1U);
  EXPECT_TRUE(node.Average().isApprox(v * 1.5));
}

}  // namespace
}  // namespace swarmtrack::estimation
