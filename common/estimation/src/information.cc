#include "swarmtrack/estimation/information.h"

#include <Eigen/Cholesky>

namespace swarmtrack::estimation {

Eigen::VectorXd Vech(const Eigen::MatrixXd& symmetric) {
  const int n = static_cast<int>(symmetric.rows());
  Eigen::VectorXd v(VechSize(n));
  int k = 0;
  for (int r = 0; r < n; ++r) {
    for (int c = r; c < n; ++c) v[k++] = 0.5 * (symmetric(r, c) + symmetric(c, r));
  }
  return v;
}

Eigen::MatrixXd Unvech(const Eigen::Ref<const Eigen::VectorXd>& v, int n) {
  Eigen::MatrixXd m(n, n);
  int k = 0;
  for (int r = 0; r < n; ++r) {
    for (int c = r; c < n; ++c) {
      m(r, c) = v[k];
      m(c, r) = v[k];
      ++k;
    }
  }
  return m;
}

Information Information::Zero(int n) { return {Eigen::MatrixXd::Zero(n, n), Eigen::VectorXd::Zero(n)}; }

Eigen::VectorXd Information::Pack() const {
  const int n = static_cast<int>(vector.size());
  Eigen::VectorXd out(VechSize(n) + n);
  out << Vech(matrix), vector;
  return out;
}

Information Information::Unpack(const Eigen::Ref<const Eigen::VectorXd>& packed, int n) {
  return {Unvech(packed.head(VechSize(n)), n), packed.segment(VechSize(n), n)};
}

std::optional<Moments> ToMoments(const Information& info, double absolute_floor) {
  if (!info.matrix.allFinite() || !info.vector.allFinite()) return std::nullopt;
  // LDL' pivots bound the eigenvalues well enough to reject matrices that are numerically
  // singular (information in one direction only) at a fraction of an eigen-decomposition's cost.
  Eigen::LDLT<Eigen::MatrixXd> ldlt(info.matrix);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return std::nullopt;
  const auto d = ldlt.vectorD();
  const double largest = d.maxCoeff();
  const double smallest = d.minCoeff();
  if (!(smallest > absolute_floor) || smallest < 1e-12 * largest) return std::nullopt;
  Moments m;
  const auto n = info.matrix.rows();
  m.covariance = ldlt.solve(Eigen::MatrixXd::Identity(n, n));
  m.covariance = 0.5 * (m.covariance + m.covariance.transpose()).eval();
  m.mean = ldlt.solve(info.vector);
  return m;
}

}  // namespace swarmtrack::estimation
