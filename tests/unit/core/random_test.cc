#include <gtest/gtest.h>

#include <cmath>

#include "swarmtrack/core/random.h"
#include "swarmtrack/core/types.h"

namespace swarmtrack {
namespace {

TEST(Rng, SameSeedSameStream) {
  Rng a = Rng::Stream(42, StreamPurpose::kBearingNoise, {3});
  Rng b = Rng::Stream(42, StreamPurpose::kBearingNoise, {3});
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.NextU64(), b.NextU64()) << "draw " << i;
}

TEST(Rng, StreamsDifferByPurposeAndIndex) {
  Rng a = Rng::Stream(42, StreamPurpose::kBearingNoise, {3});
  Rng b = Rng::Stream(42, StreamPurpose::kBearingNoise, {4});
  Rng c = Rng::Stream(42, StreamPurpose::kYawNoise, {3});
  const auto x = a.NextU64();
  EXPECT_NE(x, b.NextU64());
  EXPECT_NE(x, c.NextU64());
}

TEST(Rng, NormalHasUnitMomentsAndUniformRange) {
  constexpr std::uint64_t kSeed = 7;
  Rng rng(kSeed);
  const int n = 200000;
  double sum = 0.0;
  double sq = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = rng.Normal();
    sum += x;
    sq += x * x;
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
  }
  const double mean = sum / n;
  const double var = sq / n - mean * mean;
  EXPECT_NEAR(mean, 0.0, 0.01) << "seed " << kSeed;
  EXPECT_NEAR(var, 1.0, 0.02) << "seed " << kSeed;
}

TEST(WrapPi, WrapsIntoHalfOpenInterval) {
  EXPECT_NEAR(WrapPi(3.0 * kPi / 2.0), -kPi / 2.0, 1e-12);
  EXPECT_NEAR(WrapPi(-3.0 * kPi / 2.0), kPi / 2.0, 1e-12);
  EXPECT_NEAR(WrapPi(0.3), 0.3, 1e-15);
  EXPECT_GE(WrapPi(kPi), -kPi);
  EXPECT_LT(WrapPi(kPi), kPi);
}

}  // namespace
}  // namespace swarmtrack
