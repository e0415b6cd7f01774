#include "swarmtrack/videography/target_model.h"

#include <gtest/gtest.h>

#include <cmath>

namespace swarmtrack::videography {
namespace {

LapModelParams Params() {
  LapModelParams p;
  p.stop_at = {0.2, 0.55, 0.85};
  return p;
}

// Independent reference for the path length: the lemniscate's length by Simpson's rule on
// |dp/du| (the model integrates chords).
double PathLength(const LapModelParams& p) {
  const int n = 20000;
  double sum = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double u = 2 * kPi * i / n;
    const double v = std::hypot(p.half_length_m * std::cos(u), p.half_width_m * std::cos(2 * u));
    sum += v * (i == 0 || i == n ? 1 : (i % 2 == 1 ? 4 : 2));
  }
  return sum * (2 * kPi / n) / 3.0;
}

TEST(LapModel, NominalLapTakesTheLapTimeWithItsStops) {
  const LapModelParams p = Params();
  const Trajectory lap = DriveLap(p, 1, 0, /*nominal=*/true);
  ASSERT_EQ(lap.size(), p.Steps());
  // Back at the start after lap_s (within one step's travel), and the distance driven is the path length.
  double driven = 0.0, max_step = 0.0;
  for (std::size_t k = 1; k < lap.size(); ++k) {
    driven += (lap.xy[k] - lap.xy[k - 1]).norm();
    max_step = std::max(max_step, (lap.xy[k] - lap.xy[k - 1]).norm());
  }
  EXPECT_NEAR(driven, PathLength(p), 0.01 * PathLength(p));
  EXPECT_LT((lap.xy.back() - lap.xy.front()).norm(), max_step + 1e-9);
  // The stops: runs of steps without motion, one per stop, each about stop_s long.
  int runs = 0;
  std::vector<double> durations;
  for (std::size_t k = 1; k < lap.size(); ++k) {
    const bool still = (lap.xy[k] - lap.xy[k - 1]).norm() < 1e-9;
    const bool was = k >= 2 && (lap.xy[k - 1] - lap.xy[k - 2]).norm() < 1e-9;
    if (still && !was) {
      ++runs;
      durations.push_back(0);
    }
    if (still) durations.back() += p.dt_s;
  }
  EXPECT_EQ(runs, 3);
  for (double d : durations) EXPECT_NEAR(d, p.stop_s, p.dt_s + 1e-9);
  // Slower in the turns: the speed at the lobe ends (u = pi/2) is below that at the crossing (u = 0).
  double v_cross = 1e9, v_end = 0.0;
  for (std::size_t k = 1; k + 1 < lap.size(); ++k) {
    const double s = lap.Speed(k);
    if (s < 1e-6) continue;
    const Vec2 rel = lap.xy[k] - p.centre;
    if (std::abs(rel.x()) < 0.3) v_cross = std::min(v_cross, s);
    if (std::abs(std::abs(rel.x()) - p.half_length_m) < 0.05) v_end = std::max(v_end, s);
  }
  EXPECT_LT(v_end, v_cross);
}

TEST(LapModel, SeededAndVaried) {
  const LapModelParams p = Params();
  const Trajectory a = DriveLap(p, 7, 3), b = DriveLap(p, 7, 3), c = DriveLap(p, 7, 4);
  ASSERT_EQ(a.xy, b.xy);
  double diff = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) diff = std::max(diff, (a.xy[k] - c.xy[k]).norm());
  EXPECT_GT(diff, 0.05);
  std::string why;
  LapModelParams bad = p;
  bad.stop_at = {1.5};
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_EQ(why.rfind("stop_at", 0), 0u) << why;
  bad = p;
  bad.dt_s = 0;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_EQ(why.rfind("dt_s", 0), 0u) << why;
}

TEST(Headings, HeldWhileStopped) {
  Trajectory t;
  t.dt_s = 1.0;
  t.xy = {Vec2(0, 0), Vec2(1, 0), Vec2(2, 0), Vec2(2, 0), Vec2(2, 0), Vec2(2, 1), Vec2(2, 2)};
  const std::vector<double> h = t.Headings();
  EXPECT_NEAR(h[0], 0.0, 1e-12);
  EXPECT_NEAR(h[3], 0.0, 1e-12);  // stopped: holds east
  EXPECT_NEAR(h[6], kPi / 2, 1e-12);
}

// The sampler against the fit: the mean and covariance of many draws equal the fitted ones
// (statistical tolerance: 6 standard errors).
TEST(Gaussian, SamplesHaveTheFittedMoments) {
  const std::uint64_t seed = 804;
  Rng rng(seed);
  const int dim = 4, n_fit = 6, n_draw = 40000;
  Eigen::MatrixXd data(dim, n_fit);
  for (int j = 0; j < n_fit; ++j)
    for (int i = 0; i < dim; ++i) data(i, j) = rng.Normal(i, 1.0 + i);
  const Gaussian g = Gaussian::Fit(data, 0.1);
  // The fit itself against the textbook estimators.
  const Eigen::VectorXd mean = data.rowwise().mean();
  const Eigen::MatrixXd centred = data.colwise() - mean;
  Eigen::MatrixXd cov = centred * centred.transpose() / (n_fit - 1);
  cov.diagonal().array() += 0.01;
  ASSERT_TRUE(g.mean().isApprox(mean, 1e-12));
  ASSERT_TRUE(g.Covariance().isApprox(cov, 1e-12));
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(dim);
  Eigen::MatrixXd sum2 = Eigen::MatrixXd::Zero(dim, dim);
  for (int k = 0; k < n_draw; ++k) {
    const Eigen::VectorXd v = g.Sample(rng);
    sum += v;
    sum2 += v * v.transpose();
  }
  const Eigen::VectorXd m = sum / n_draw;
  const Eigen::MatrixXd c = sum2 / n_draw - m * m.transpose();
  for (int i = 0; i < dim; ++i) {
    EXPECT_NEAR(m[i], mean[i], 6 * std::sqrt(cov(i, i) / n_draw)) << "seed " << seed;
    for (int j = 0; j < dim; ++j) {
      EXPECT_NEAR(c(i, j), cov(i, j), 6 * std::sqrt((cov(i, i) * cov(j, j) + cov(i, j) * cov(i, j)) / n_draw))
          << "seed " << seed << " (" << i << "," << j << ")";
    }
  }
}

TEST(TrajectoryDistribution, MeanOfLapsAndSamplesNearIt) {
  const LapModelParams p = Params();
  std::vector<Trajectory> laps;
  for (std::uint64_t i = 0; i < 10; ++i) laps.push_back(DriveLap(p, 5, i));
  const TrajectoryDistribution d = TrajectoryDistribution::Fit(laps, 0.05);
  const Trajectory mean = d.Mean();
  ASSERT_EQ(mean.size(), laps[0].size());
  for (std::size_t k = 0; k < mean.size(); k += 17) {
    Vec2 m = Vec2::Zero();
    for (const auto& l : laps) m += l.xy[k] / 10.0;
    EXPECT_TRUE(mean.xy[k].isApprox(m, 1e-12));
  }
  Rng rng(805);
  const Trajectory s = d.Sample(rng);
  ASSERT_EQ(s.size(), mean.size());
  EXPECT_DOUBLE_EQ(s.height_m, p.height_m);
}

}  // namespace
}  // namespace swarmtrack::videography
