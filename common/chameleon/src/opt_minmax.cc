// OptMinMax (eq. 21-22) as an exact minimax through the epigraph form
//   min_{p, t} t   s.t.  J_i(p) - t <= 0  (i = 1..n),  h_min <= z <= h_max,
// solved with NLopt's SLSQP. Unlike a smoothed max (log-sum-exp, p-norm) this keeps the kinks
// of max_i J_i and converges to the true minimax point with its active set.

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>

#include "solvers.h"

namespace swarmtrack::chameleon::internal {

namespace {

struct Context {
  const PositioningProblem* pb;
  double length_scale;  // SLSQP works in q = p / L so that all variables are O(1)
  int evaluations = 0;
};

double Objective(unsigned n, const double* v, double* grad, void* /*data*/) {
  if (grad != nullptr) {
    std::fill(grad, grad + n, 0.0);
    grad[3] = 1.0;
  }
  return v[3];
}

void Constraints(unsigned m, double* result, unsigned n, const double* v, double* grad, void* data) {
  auto* ctx = static_cast<Context*>(data);
  ++ctx->evaluations;
  const PositioningProblem& pb = *ctx->pb;
  const double l = ctx->length_scale;
  const Vec3 p(v[0] * l, v[1] * l, v[2] * l);
  for (unsigned i = 0; i < m; ++i) {
    const double ji = TargetIndex(pb, i, p);
    result[i] = ji - v[3];
    if (grad != nullptr) {
      double* g = grad + static_cast<std::size_t>(i) * n;
      if (std::isfinite(ji)) {
        const Vec3 gi = TargetIndexGradient(pb, i, p) * l;
        g[0] = gi.x();
        g[1] = gi.y();
        g[2] = gi.z();
      } else {
        g[0] = g[1] = g[2] = 0.0;
      }
      g[3] = -1.0;
    }
  }
}

}  // namespace

PositioningResult SolveOptMinMax(const PositioningProblem& pb, const Vec3& start,
                                 const SolveOptions& options) {
  PositioningResult out;
  const std::size_t n = pb.size();
  double xmin = start.x(), xmax = start.x(), ymin = start.y(), ymax = start.y();
  for (const auto& t : pb.targets) {
    xmin = std::min(xmin, t.x());
    xmax = std::max(xmax, t.x());
    ymin = std::min(ymin, t.y());
    ymax = std::max(ymax, t.y());
  }
  Context ctx{&pb, pb.h_max, 0};
  const double l = ctx.length_scale;
  // Every J_i grows with the horizontal distance to target i, so the minimax point lies over
  // the targets' bounding box (moving towards it shortens every distance); bounding x, y there
  // only keeps SLSQP's line search from wandering.
  const double margin = 1.0;
  try {
    nlopt::opt opt(nlopt::LD_SLSQP, 4);
    opt.set_lower_bounds({(xmin - margin) / l, (ymin - margin) / l, pb.h_min / l, 0.0});
    opt.set_upper_bounds({(xmax + margin) / l, (ymax + margin) / l, pb.h_max / l, HUGE_VAL});
    opt.set_min_objective(Objective, nullptr);
    // NLopt only returns iterates that satisfy the constraints within this tolerance; SLSQP's
    // last steps violate them by ~1e-14, so a tighter value would hand back the start point.
    const std::vector<double> tol(n, 1e-11 * std::max(1.0, MinMaxIndex(pb, start)));
    opt.add_inequality_mconstraint(Constraints, &ctx, tol);
    opt.set_xtol_rel(options.tolerance);
    opt.set_ftol_rel(options.tolerance);
    opt.set_maxeval(std::max(10, 4 * options.max_iterations));
    std::vector<double> v{start.x() / l, start.y() / l, start.z() / l, MinMaxIndex(pb, start)};
    double f = 0.0;
    nlopt::result res = nlopt::FAILURE;
    // SLSQP's quasi-Newton Hessian comes only from the constraints (the objective t is linear);
    // when it degenerates, the line search gives up with ROUNDOFF_LIMITED far from the optimum.
    // Restarting from the last iterate resets the Hessian; stop once a restart stops improving.
    double previous = MinMaxIndex(pb, start);
    for (int attempt = 0; attempt < 8; ++attempt) {
      try {
        res = opt.optimize(v, f);
      } catch (const nlopt::roundoff_limited&) {
        res = nlopt::ROUNDOFF_LIMITED;  // v holds the last iterate
      }
      if (res != nlopt::ROUNDOFF_LIMITED) break;
      const double now = MinMaxIndex(pb, Vec3(v[0] * l, v[1] * l, v[2] * l));
      if (!std::isfinite(now) || !(now < previous * (1.0 - 1e-12))) break;
      previous = now;
      v[3] = now;
    }
    const Vec3 p(v[0] * l, v[1] * l, v[2] * l);
    out.iterations = ctx.evaluations;
    const double j = MinMaxIndex(pb, p);
    const double j0 = MinMaxIndex(pb, start);
    if (!p.allFinite() || !std::isfinite(j)) {
      out.status = ErrorCode::kNumericalFailure;
      out.message = "SLSQP returned a non-finite point";
      out.position = start;
      out.index = j0;
      return out;
    }
    // A roundoff stop can leave the last iterate marginally infeasible in t; the start is a
    // fallback that is never worse than the reported point.
    if (j > j0) {
      out.position = start;
      out.index = j0;
    } else {
      out.position = p;
      out.index = j;
    }
    out.status = res == nlopt::MAXEVAL_REACHED ? ErrorCode::kNotConverged : ErrorCode::kOk;
    if (out.status != ErrorCode::kOk) out.message = "SLSQP stopped on its evaluation limit";
  } catch (const std::exception& e) {
    out.status = ErrorCode::kNumericalFailure;
    out.message = std::string("SLSQP: ") + e.what();
    out.position = start;
    out.index = MinMaxIndex(pb, start);
  }
  return out;
}

}  // namespace swarmtrack::chameleon::internal
