#pragma once
/// Optimal camera-to-target allocation (§3.6): the Hungarian algorithm (shortest augmenting
/// paths with potentials, O(r^2 c)) on a rectangular cost matrix.

#include <Eigen/Core>
#include <vector>

#include "swarmtrack/chameleon/camera.h"
#include "swarmtrack/chameleon/status.h"

namespace swarmtrack::chameleon {

/// Solution of a rectangular linear assignment problem.
struct Assignment {
  ErrorCode status = ErrorCode::kOk;
  /// row_to_col[r] = column given to row r, or -1 when there are more rows than columns.
  std::vector<int> row_to_col;
  /// col_to_row[c] = row given column c, or -1.
  std::vector<int> col_to_row;
  double total_cost = 0.0;  ///< sum of cost(r, row_to_col[r]) over assigned rows
};

/// Minimum-cost assignment of min(rows, cols) pairs, each row and column used at most once.
/// Every entry must be finite (kInvalidInput otherwise).
Assignment SolveAssignment(const Eigen::MatrixXd& cost);

/// Verticality deficit gamma [rad] of target j seen from camera i: rows = cameras, cols = targets.
/// cameras_w are nodal-point positions [m]; a target at or above a camera gets pi/2 + the
/// elevation so that it is never preferred.
Eigen::MatrixXd VerticalityCost(const std::vector<Vec3>& cameras_w,
                                const std::vector<Vec3>& targets_w);

/// Allocation maximising total verticality (minimising the sum of gamma over assigned pairs).
/// With more cameras than targets some cameras stay idle (-1); with more targets than cameras
/// some targets stay untracked.
Assignment AllocateCameras(const std::vector<Vec3>& cameras_w, const std::vector<Vec3>& targets_w);

}  // namespace swarmtrack::chameleon
