#include "swarmtrack/chameleon/assignment.h"

#include <cmath>
#include <limits>

#include "swarmtrack/chameleon/geolocation.h"

namespace swarmtrack::chameleon {

namespace {

// Shortest-augmenting-path Hungarian algorithm with row/column potentials (Kuhn-Munkres in the
// Jonker-Volgenant form) for rows <= cols; 1-based internally so that column 0 is the virtual
// start of every augmenting path.
void HungarianRowsLeCols(const Eigen::MatrixXd& a, std::vector<int>* row_to_col) {
  const int n = static_cast<int>(a.rows());
  const int m = static_cast<int>(a.cols());
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(static_cast<std::size_t>(n) + 1, 0.0), v(static_cast<std::size_t>(m) + 1, 0.0);
  std::vector<int> p(static_cast<std::size_t>(m) + 1, 0), way(static_cast<std::size_t>(m) + 1, 0);
  auto at = [](auto& vec, int i) -> auto& { return vec[static_cast<std::size_t>(i)]; };
  for (int i = 1; i <= n; ++i) {
    at(p, 0) = i;
    int j0 = 0;
    std::vector<double> minv(static_cast<std::size_t>(m) + 1, inf);
    std::vector<char> used(static_cast<std::size_t>(m) + 1, 0);
    do {
      at(used, j0) = 1;
      const int i0 = at(p, j0);
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (at(used, j)) continue;
        const double cur = a(i0 - 1, j - 1) - at(u, i0) - at(v, j);
        if (cur < at(minv, j)) {
          at(minv, j) = cur;
          at(way, j) = j0;
        }
        if (at(minv, j) < delta) {
          delta = at(minv, j);
          j1 = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        if (at(used, j)) {
          at(u, at(p, j)) += delta;
          at(v, j) -= delta;
        } else {
          at(minv, j) -= delta;
        }
      }
      j0 = j1;
    } while (at(p, j0) != 0);
    do {
      const int j1 = at(way, j0);
      at(p, j0) = at(p, j1);
      j0 = j1;
    } while (j0 != 0);
  }
  row_to_col->assign(static_cast<std::size_t>(n), -1);
  for (int j = 1; j <= m; ++j) {
    if (at(p, j) != 0) (*row_to_col)[static_cast<std::size_t>(at(p, j) - 1)] = j - 1;
  }
}

}  // namespace

Assignment SolveAssignment(const Eigen::MatrixXd& cost) {
  Assignment out;
  const auto rows = static_cast<std::size_t>(cost.rows());
  const auto cols = static_cast<std::size_t>(cost.cols());
  out.row_to_col.assign(rows, -1);
  out.col_to_row.assign(cols, -1);
  if (!cost.allFinite()) {
    out.status = ErrorCode::kInvalidInput;
    return out;
  }
  if (rows == 0 || cols == 0) return out;
  if (rows <= cols) {
    HungarianRowsLeCols(cost, &out.row_to_col);
    for (std::size_t r = 0; r < rows; ++r) {
      const int c = out.row_to_col[r];
      if (c >= 0) out.col_to_row[static_cast<std::size_t>(c)] = static_cast<int>(r);
    }
  } else {
    // More rows than columns: solve the transpose so that every column gets a row.
    const Eigen::MatrixXd t = cost.transpose();
    HungarianRowsLeCols(t, &out.col_to_row);
    for (std::size_t c = 0; c < cols; ++c) {
      const int r = out.col_to_row[c];
      if (r >= 0) out.row_to_col[static_cast<std::size_t>(r)] = static_cast<int>(c);
    }
  }
  for (std::size_t r = 0; r < rows; ++r) {
    const int c = out.row_to_col[r];
    if (c >= 0) out.total_cost += cost(static_cast<Eigen::Index>(r), c);
  }
  return out;
}

Eigen::MatrixXd VerticalityCost(const std::vector<Vec3>& cameras_w,
                                const std::vector<Vec3>& targets_w) {
  Eigen::MatrixXd c(static_cast<Eigen::Index>(cameras_w.size()),
                    static_cast<Eigen::Index>(targets_w.size()));
  for (std::size_t i = 0; i < cameras_w.size(); ++i) {
    for (std::size_t j = 0; j < targets_w.size(); ++j) {
      const Vec3 d = targets_w[j] - cameras_w[i];
      // gamma = angle between the line of sight and the downward vertical, in [0, pi].
      c(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
          std::atan2(std::hypot(d.x(), d.y()), -d.z());
    }
  }
  return c;
}

Assignment AllocateCameras(const std::vector<Vec3>& cameras_w, const std::vector<Vec3>& targets_w) {
  return SolveAssignment(VerticalityCost(cameras_w, targets_w));
}

}  // namespace swarmtrack::chameleon
