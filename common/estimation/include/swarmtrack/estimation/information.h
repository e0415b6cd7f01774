#pragma once
/// Information-form helpers: packing symmetric matrices into consensus payloads and back.

#include <optional>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>

namespace swarmtrack::estimation {

/// Number of unique entries of a symmetric n x n matrix.
constexpr int VechSize(int n) { return n * (n + 1) / 2; }

/// Information pair (Y, y) of a Gaussian with mean x and covariance P: Y = P^-1, y = Y x, of
/// fixed dimension N (2-D measurements, 4-state filter): no allocation on the hot path. Packed for
/// consensus as [upper triangle of Y row by row; y].
template <int N>
struct FixedInformation {
  Eigen::Matrix<double, N, N> matrix = Eigen::Matrix<double, N, N>::Zero();
  Eigen::Matrix<double, N, 1> vector = Eigen::Matrix<double, N, 1>::Zero();

  template <typename Derived>
  static FixedInformation Unpack(const Eigen::DenseBase<Derived>& packed) {
    FixedInformation out;
    int k = 0;
    for (int r = 0; r < N; ++r) {
      for (int c = r; c < N; ++c) {
        out.matrix(r, c) = packed[k];
        out.matrix(c, r) = packed[k];
        ++k;
      }
    }
    for (int i = 0; i < N; ++i) out.vector[i] = packed[k + i];
    return out;
  }
  template <typename Derived>
  void PackInto(Eigen::DenseBase<Derived>& packed) const {
    int k = 0;
    for (int r = 0; r < N; ++r) {
      for (int c = r; c < N; ++c) packed[k++] = 0.5 * (matrix(r, c) + matrix(c, r));
    }
    for (int i = 0; i < N; ++i) packed[k + i] = vector[i];
  }
};

template <int N>
struct FixedMoments {
  Eigen::Matrix<double, N, 1> mean;
  Eigen::Matrix<double, N, N> covariance;
};

template <int N>
std::optional<FixedMoments<N>> ToMoments(const FixedInformation<N>& info, double absolute_floor = 1e-12) {
  if (!info.matrix.allFinite() || !info.vector.allFinite()) return std::nullopt;
  // The Cholesky pivots bound the eigenvalues well enough to reject numerically singular
  // matrices (information in one direction only); for N <= 4 Eigen inverts in closed form.
  Eigen::LLT<Eigen::Matrix<double, N, N>> llt(info.matrix);
  if (llt.info() != Eigen::Success) return std::nullopt;
  const Eigen::Matrix<double, N, 1> pivots = llt.matrixLLT().diagonal().cwiseAbs2();
  const double largest = pivots.maxCoeff();
  const double smallest = pivots.minCoeff();
  if (!(smallest > absolute_floor) || smallest < 1e-12 * largest) return std::nullopt;
  FixedMoments<N> m;
  m.covariance = info.matrix.inverse();
  m.covariance = (0.5 * (m.covariance + m.covariance.transpose())).eval();
  m.mean = m.covariance * info.vector;
  return m;
}

}  // namespace swarmtrack::estimation
