#include "swarmtrack/chameleon/assignment.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <numeric>

#include "swarmtrack/core/random.h"

namespace swarmtrack::chameleon {
namespace {

// Minimum over all injective maps of the smaller side into the larger one.
double BruteForce(const Eigen::MatrixXd& c) {
  const bool rows_small = c.rows() <= c.cols();
  const Eigen::MatrixXd a = rows_small ? c : Eigen::MatrixXd(c.transpose());
  std::vector<int> cols(static_cast<std::size_t>(a.cols()));
  std::iota(cols.begin(), cols.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  // Permutations of all columns; the first rows() entries are the chosen ones.
  do {
    double s = 0;
    for (Eigen::Index r = 0; r < a.rows(); ++r) s += a(r, cols[static_cast<std::size_t>(r)]);
    best = std::min(best, s);
  } while (std::next_permutation(cols.begin(), cols.end()));
  return best;
}

void CheckValid(const Assignment& a, const Eigen::MatrixXd& c) {
  const auto k = static_cast<std::size_t>(std::min(c.rows(), c.cols()));
  std::size_t assigned = 0;
  std::vector<int> seen(static_cast<std::size_t>(c.cols()), 0);
  double total = 0;
  for (std::size_t r = 0; r < a.row_to_col.size(); ++r) {
    const int col = a.row_to_col[r];
    if (col < 0) continue;
    ++assigned;
    ASSERT_EQ(seen[static_cast<std::size_t>(col)]++, 0) << "column used twice";
    ASSERT_EQ(a.col_to_row[static_cast<std::size_t>(col)], static_cast<int>(r));
    total += c(static_cast<Eigen::Index>(r), col);
  }
  EXPECT_EQ(assigned, k);
  EXPECT_NEAR(total, a.total_cost, 1e-9);
}

TEST(Hungarian, KnownSquareInstance) {
  Eigen::MatrixXd c(3, 3);
  c << 4, 1, 3,
       2, 0, 5,
       3, 2, 2;
  const Assignment a = SolveAssignment(c);
  ASSERT_EQ(a.status, ErrorCode::kOk);
  EXPECT_DOUBLE_EQ(a.total_cost, 5.0);  // (0,1) + (1,0) + (2,2) = 1 + 2 + 2
  EXPECT_EQ(a.row_to_col, (std::vector<int>{1, 0, 2}));
}

TEST(Hungarian, NotGreedy) {
  // Greedy takes (0,0) = 1 and is left with (1,1) = 100; optimal is 2 + 2.
  Eigen::MatrixXd c(2, 2);
  c << 1, 2,
       2, 100;
  EXPECT_DOUBLE_EQ(SolveAssignment(c).total_cost, 4.0);
}

TEST(Hungarian, MatchesBruteForceOnRandomInstances) {
  for (std::uint64_t seed = 1; seed <= 300; ++seed) {
    Rng rng(DeriveSeed(seed, {static_cast<std::uint64_t>(StreamPurpose::kTest)}));
    const auto rows = static_cast<Eigen::Index>(1 + rng.NextU64() % 7);
    const auto cols = static_cast<Eigen::Index>(1 + rng.NextU64() % 7);
    Eigen::MatrixXd c(rows, cols);
    const bool integer = rng.Bernoulli(0.3);  // ties exercise the degenerate paths
    for (Eigen::Index i = 0; i < rows; ++i)
      for (Eigen::Index j = 0; j < cols; ++j)
        c(i, j) = integer ? std::floor(rng.Uniform(0, 4)) : rng.Uniform(-10, 10);
    const Assignment a = SolveAssignment(c);
    ASSERT_EQ(a.status, ErrorCode::kOk) << "seed " << seed;
    CheckValid(a, c);
    EXPECT_NEAR(a.total_cost, BruteForce(c), 1e-9) << "seed " << seed << " (" << rows << "x" << cols << ")\n" << c;
  }
}

TEST(Hungarian, RejectsNonFinite) {
  Eigen::MatrixXd c = Eigen::MatrixXd::Ones(2, 2);
  c(1, 0) = kNaN;
  EXPECT_EQ(SolveAssignment(c).status, ErrorCode::kInvalidInput);
  EXPECT_EQ(SolveAssignment(Eigen::MatrixXd(0, 3)).status, ErrorCode::kOk);
}

TEST(Allocation, MaximisesVerticality) {
  // Two cameras 10 m apart at 20 m; each target lies right below one of them.
  const std::vector<Vec3> cams{{0, 0, 20}, {10, 0, 20}};
  const std::vector<Vec3> targets{{10, 0, 0}, {0, 0, 0}};
  Assignment a = AllocateCameras(cams, targets);
  EXPECT_EQ(a.row_to_col, (std::vector<int>{1, 0}));
  EXPECT_NEAR(a.total_cost, 0.0, 1e-12);
  // More cameras than targets: the idle camera is the one far away.
  const std::vector<Vec3> cams3{{0, 0, 20}, {100, 0, 20}, {10, 0, 20}};
  a = AllocateCameras(cams3, targets);
  EXPECT_EQ(a.row_to_col, (std::vector<int>{1, -1, 0}));
  // More targets than cameras: the nearest-to-vertical target is tracked.
  const std::vector<Vec3> t3{{50, 0, 0}, {1, 0, 0}, {-30, 0, 0}};
  a = AllocateCameras({{0, 0, 20}}, t3);
  EXPECT_EQ(a.row_to_col, (std::vector<int>{1}));
  EXPECT_EQ(a.col_to_row, (std::vector<int>{-1, 0, -1}));
}

}  // namespace
}  // namespace swarmtrack::chameleon
