// Consistency of the distributed Kalman filter (hybrid consensus on measurements and information):
// on a complete graph with omega = n it is the centralized filter, so its NEES must sit inside the
// chi-square bounds.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "swarmtrack/core/random.h"
#include "swarmtrack/estimation/consensus.h"
#include "swarmtrack/estimation/consensus_kalman_filter.h"

namespace swarmtrack::estimation {
namespace {

// Wilson-Hilferty approximation of the chi-square quantile with k degrees of freedom.
double ChiSquareQuantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

void ConsensusRound(std::vector<ConsensusNode>& nodes, std::vector<Eigen::VectorXd> values, protocol::Exchange ex,
                    std::uint64_t step) {
  const auto n = nodes.size();
  std::vector<protocol::ConsensusPacket> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    nodes[i].Start(step, ex, values[i], static_cast<std::uint16_t>(n - 1));
    out[i].header.sender = static_cast<VehicleId>(i);
    nodes[i].Emit(&out[i]);
  }
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<protocol::ConsensusPacket> inbox;
    for (std::size_t j = 0; j < n; ++j) {
      if (j != i) inbox.push_back(out[j]);
    }
    nodes[i].Absorb(inbox);
  }
}

TEST(ConsensusKalmanFilter, NeesInsideChiSquareBoundsOnCompleteGraph) {
  constexpr std::uint64_t kSeed = 2024;
  constexpr int kRuns = 60;
  constexpr int kSteps = 120;
  constexpr int kNodes = 4;
  const double dt = 0.1;
  const double sigma_a = 0.5;
  const double sigma_z = 0.4;
  KalmanParams params;
  params.accel_sigma_mps2 = sigma_a;
  params.innovation_weight = kNodes;
  params.lost_position_sigma_m = 1e6;
  const Mat4 f = ConsensusKalmanFilter::Transition(dt);
  const Mat4 q = ConsensusKalmanFilter::ProcessNoise(dt, sigma_a);
  const Mat4 q_sqrt = q.llt().matrixL();
  const Mat2 r = sigma_z * sigma_z * Mat2::Identity();
  Rng rng(kSeed);

  std::vector<double> nees_sum(kSteps, 0.0);
  for (int run = 0; run < kRuns; ++run) {
    Vec4 truth(0.0, 0.0, 1.0, -0.5);
    Mat4 p0 = Mat4::Identity();
    std::vector<ConsensusKalmanFilter> filters;
    std::vector<ConsensusNode> nodes;
    const Vec4 x0 = truth + Vec4(rng.Normal(), rng.Normal(), rng.Normal(), rng.Normal());
    for (int i = 0; i < kNodes; ++i) {
      filters.emplace_back(params);
      filters.back().Initialize(x0, p0);
      nodes.emplace_back(static_cast<VehicleId>(i), ConsensusScheme::kRatio);
    }
    for (int k = 0; k < kSteps; ++k) {
      truth = f * truth + q_sqrt * Vec4(rng.Normal(), rng.Normal(), rng.Normal(), rng.Normal());
      std::vector<Eigen::VectorXd> payloads;
      for (int i = 0; i < kNodes; ++i) {
        filters[static_cast<std::size_t>(i)].Predict(dt);
        const Vec2 z = truth.head<2>() + sigma_z * Vec2(rng.Normal(), rng.Normal());
        payloads.push_back(filters[static_cast<std::size_t>(i)].FilterPayload(z, r));
      }
      ConsensusRound(nodes, payloads, protocol::Exchange::kFilter, static_cast<std::uint64_t>(k));
      payloads.clear();
      for (int i = 0; i < kNodes; ++i) {
        ASSERT_TRUE(filters[static_cast<std::size_t>(i)].ApplyFilterAverage(nodes[static_cast<std::size_t>(i)].Average()));
        payloads.push_back(filters[static_cast<std::size_t>(i)].EstimatePayload());
      }
      ConsensusRound(nodes, payloads, protocol::Exchange::kEstimateWls, static_cast<std::uint64_t>(k));
      for (int i = 0; i < kNodes; ++i) {
        ASSERT_TRUE(filters[static_cast<std::size_t>(i)].ApplyEstimateAverage(nodes[static_cast<std::size_t>(i)].Average()));
      }
      const auto& kf = filters[0];
      const Vec4 e = kf.mean() - truth;
      nees_sum[static_cast<std::size_t>(k)] += e.dot(kf.covariance().ldlt().solve(e));
    }
  }
  // Per step, the sum over runs of NEES is chi-square with 4 * kRuns degrees of freedom.
  const double lo = ChiSquareQuantile(4.0 * kRuns, -2.576) / kRuns;
  const double hi = ChiSquareQuantile(4.0 * kRuns, 2.576) / kRuns;
  int outside = 0;
  double total = 0.0;
  for (int k = 0; k < kSteps; ++k) {
    const double avg = nees_sum[static_cast<std::size_t>(k)] / kRuns;
    total += avg;
    if (avg < lo || avg > hi) ++outside;
  }
  EXPECT_LE(outside, kSteps / 20) << "seed " << kSeed << ": " << outside << " of " << kSteps
                                  << " steps outside [" << lo << ", " << hi << "]";
  EXPECT_NEAR(total / kSteps, 4.0, 0.4) << "seed " << kSeed;
}

TEST(ConsensusKalmanFilter, UninitializedNodeAdoptsTheTeamsFilter) {
  KalmanParams params;
  ConsensusKalmanFilter informed(params);
  ConsensusKalmanFilter newcomer(params);
  informed.Initialize(Vec4(1, 2, 3, 4), Mat4::Identity());
  const Eigen::VectorXd avg = 0.5 * (informed.EstimatePayload() + newcomer.EstimatePayload());
  ASSERT_TRUE(newcomer.ApplyEstimateAverage(avg));
  EXPECT_TRUE(newcomer.mean().isApprox(Vec4(1, 2, 3, 4)));
  // Averaging with a node that knows nothing halves the information (conservative).
  EXPECT_TRUE(newcomer.covariance().isApprox(2.0 * Mat4::Identity()));
}

TEST(ConsensusKalmanFilter, PositionOnlyInformationDoesNotInitialize) {
  KalmanParams params;
  ConsensusKalmanFilter f(params);
  const Eigen::VectorXd payload = f.FilterPayload(Vec2(1.0, 1.0), Mat2::Identity());
  EXPECT_FALSE(f.ApplyFilterAverage(payload));
  EXPECT_FALSE(f.initialized());
}

}  // namespace
}  // namespace swarmtrack::estimation
