// OptUniform (eq. 18) as bounded nonlinear least squares on Ceres.
//
// J = 1/2 sum_i [r_d,i^2 + r_x,i^2 + r_y,i^2] with
//   r_d = sqrt(c_i) (d_i - h_min),  r_x = sqrt(w_i) (x - x_i) / (z - z_i),  r_y likewise,
// c_i = eps_i eps_d / (f_i - r_lim h_min)^2, w_i = eps_i eps_g. Splitting tan(gamma) into its x
// and y parts keeps every residual smooth where the vehicle is right above a target (rho = 0),
// where the single residual rho/h would have a kink.

#include <ceres/ceres.h>

#include <chrono>
#include <cmath>

#include "solvers.h"

namespace swarmtrack::chameleon::internal {

namespace {

class UniformCost final : public ceres::CostFunction {
 public:
  explicit UniformCost(const PositioningProblem& pb) : pb_(pb) {
    set_num_residuals(static_cast<int>(3 * pb.size()));
    mutable_parameter_block_sizes()->push_back(3);
    sqrt_c_.reserve(pb.size());
    sqrt_w_.reserve(pb.size());
    for (std::size_t i = 0; i < pb.size(); ++i) {
      sqrt_c_.push_back(std::sqrt(pb.DistanceCoefficient(i)));
      sqrt_w_.push_back(std::sqrt(pb.Weight(i) * pb.EpsGamma()));
    }
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* p = parameters[0];
    for (std::size_t i = 0; i < pb_.size(); ++i) {
      const Vec3& t = pb_.targets[i];
      const double dx = p[0] - t.x(), dy = p[1] - t.y(), dz = p[2] - t.z();
      // Below or level with a target the verticality term is undefined; tell Ceres the step is
      // infeasible rather than returning inf.
      if (!(dz > 0.0)) return false;
      const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
      const double inv_h = 1.0 / dz;
      double* r = residuals + 3 * i;
      r[0] = sqrt_c_[i] * (d - pb_.h_min);
      r[1] = sqrt_w_[i] * dx * inv_h;
      r[2] = sqrt_w_[i] * dy * inv_h;
      if (jacobians != nullptr && jacobians[0] != nullptr) {
        double* j = jacobians[0] + 9 * i;  // row-major, 3 rows x 3 columns per target
        const double k = sqrt_c_[i] / d;
        j[0] = k * dx;
        j[1] = k * dy;
        j[2] = k * dz;
        j[3] = sqrt_w_[i] * inv_h;
        j[4] = 0.0;
        j[5] = -sqrt_w_[i] * dx * inv_h * inv_h;
        j[6] = 0.0;
        j[7] = sqrt_w_[i] * inv_h;
        j[8] = -sqrt_w_[i] * dy * inv_h * inv_h;
      }
    }
    return true;
  }

 private:
  const PositioningProblem& pb_;
  std::vector<double> sqrt_c_, sqrt_w_;
};

}  // namespace

PositioningResult SolveOptUniform(const PositioningProblem& pb, const Vec3& start,
                                  const SolveOptions& options) {
  PositioningResult out;
  double x[3] = {start.x(), start.y(), start.z()};
  UniformCost cost(pb);
  ceres::Problem::Options popts;
  popts.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  // One residual block, no deletions: skip the bookkeeping meant for large dynamic problems.
  popts.enable_fast_removal = false;
  ceres::Problem problem(popts);
  problem.AddResidualBlock(&cost, nullptr, x);
  problem.SetParameterLowerBound(x, 2, pb.h_min);
  problem.SetParameterUpperBound(x, 2, pb.h_max);

  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = options.tolerance;
  so.gradient_tolerance = options.tolerance * 1e-4;
  so.parameter_tolerance = options.tolerance;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);

  out.iterations = static_cast<int>(summary.iterations.size());
  const Vec3 p(x[0], x[1], x[2]);
  if (!summary.IsSolutionUsable() || !p.allFinite()) {
    out.status = ErrorCode::kNumericalFailure;
    out.message = summary.message;
    out.position = start;
    out.index = UniformIndex(pb, start);
    return out;
  }
  out.position = p;
  out.index = UniformIndex(pb, p);
  out.status = summary.termination_type == ceres::CONVERGENCE ? ErrorCode::kOk : ErrorCode::kNotConverged;
  if (out.status != ErrorCode::kOk) out.message = summary.message;
  return out;
}

}  // namespace swarmtrack::chameleon::internal
