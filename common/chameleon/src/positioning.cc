#include "swarmtrack/chameleon/positioning.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "solvers.h"

namespace swarmtrack::chameleon {

namespace {

constexpr double kCoincidentTargetsM = 1e-6;

bool Finite(const Vec3& v) { return v.allFinite(); }

double MaxFocal(const std::vector<double>& f) {
  double m = 0.0;
  for (double x : f) m = std::max(m, x);
  return m;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Configuration

bool PositioningProblem::IsValid(std::string* why) const {
  std::ostringstream msg;
  auto fail = [&]() {
    if (why) *why = msg.str();
    return false;
  };
  if (!std::isfinite(h_min)) return msg << "h_min must be finite", fail();
  if (!std::isfinite(h_max)) return msg << "h_max must be finite", fail();
  if (h_min <= 0.0) return msg << "h_min must be > 0 (got " << h_min << ")", fail();
  if (h_min >= h_max) return msg << "h_min (" << h_min << ") must be < h_max (" << h_max << ")", fail();
  if (!std::isfinite(gamma_lim_rad) || gamma_lim_rad <= 0.0 || gamma_lim_rad >= kPi / 2)
    return msg << "gamma_lim_rad must be in (0, pi/2) (got " << gamma_lim_rad << ")", fail();
  if (targets.empty()) return msg << "targets must not be empty", fail();
  for (std::size_t i = 0; i < targets.size(); ++i) {
    if (!Finite(targets[i])) return msg << "targets[" << i << "] is not finite", fail();
    if (targets[i].z() >= h_min)
      return msg << "targets[" << i << "] z = " << targets[i].z() << " is not below h_min = " << h_min, fail();
  }
  if (focal_m.size() != targets.size())
    return msg << "focal_m has " << focal_m.size() << " entries for " << targets.size() << " targets", fail();
  for (std::size_t i = 0; i < focal_m.size(); ++i) {
    if (!std::isfinite(focal_m[i]) || focal_m[i] <= 0.0)
      return msg << "focal_m[" << i << "] must be finite and > 0 (got " << focal_m[i] << ")", fail();
  }
  if (!weights.empty() && weights.size() != targets.size())
    return msg << "weights has " << weights.size() << " entries for " << targets.size() << " targets", fail();
  for (std::size_t i = 0; i < weights.size(); ++i) {
    if (!std::isfinite(weights[i]) || weights[i] <= 0.0)
      return msg << "weights[" << i << "] must be finite and > 0 (got " << weights[i] << ")", fail();
  }
  if (!std::isnan(r_lim) && (!std::isfinite(r_lim) || r_lim <= 0.0))
    return msg << "r_lim must be finite and > 0, or NaN for the default (got " << r_lim << ")", fail();
  const double rl = RLim();
  for (std::size_t i = 0; i < focal_m.size(); ++i) {
    // Eq. (15) divides by f_i - r_lim h_min: the admissible limit must be below the best ratio.
    if (focal_m[i] <= rl * h_min)
      return msg << "focal_m[" << i << "] = " << focal_m[i] << " must exceed r_lim * h_min = " << rl * h_min, fail();
  }
  for (std::size_t i = 0; i < targets.size(); ++i) {
    for (std::size_t j = i + 1; j < targets.size(); ++j) {
      if ((targets[i] - targets[j]).norm() < kCoincidentTargetsM)
        return msg << "targets[" << i << "] and targets[" << j << "] coincide", fail();
    }
  }
  return true;
}

double PositioningProblem::RLim() const {
  if (!std::isnan(r_lim)) return r_lim;
  return (MaxFocal(focal_m) / h_min) / 30.0;
}
double PositioningProblem::EpsD() const {
  const double r = RLim();
  return r * r;
}
double PositioningProblem::EpsGamma() const {
  const double t = std::tan(gamma_lim_rad);
  return 1.0 / (t * t);
}
double PositioningProblem::Weight(std::size_t i) const { return weights.empty() ? 1.0 : weights[i]; }
double PositioningProblem::DistanceCoefficient(std::size_t i) const {
  const double a = focal_m[i] - RLim() * h_min;
  return Weight(i) * EpsD() / (a * a);
}

// ---------------------------------------------------------------------------------------------
// Indices and metrics

double TargetIndex(const PositioningProblem& pb, std::size_t i, const Vec3& p) {
  const Vec3 d = p - pb.targets[i];
  const double h = d.z();
  if (!(h > 0.0)) return std::numeric_limits<double>::infinity();
  const double dist = d.norm();
  const double rho2 = d.x() * d.x() + d.y() * d.y();
  const double e = dist - pb.h_min;
  return 0.5 * pb.DistanceCoefficient(i) * e * e + 0.5 * pb.Weight(i) * pb.EpsGamma() * rho2 / (h * h);
}

double UniformIndex(const PositioningProblem& pb, const Vec3& p) {
  double s = 0.0;
  for (std::size_t i = 0; i < pb.size(); ++i) s += TargetIndex(pb, i, p);
  return s;
}

double MinMaxIndex(const PositioningProblem& pb, const Vec3& p) {
  double m = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < pb.size(); ++i) m = std::max(m, TargetIndex(pb, i, p));
  return m;
}

double ApproximateIndex(const PositioningProblem& pb, const Vec3& p) {
  double s = 0.0;
  for (std::size_t i = 0; i < pb.size(); ++i) {
    const Vec3 d = p - pb.targets[i];
    const double h = d.z();
    if (!(h > 0.0)) return std::numeric_limits<double>::infinity();
    const double rho2 = d.x() * d.x() + d.y() * d.y();
    s += 0.5 * pb.DistanceCoefficient(i) * (d.squaredNorm() - pb.h_min * pb.h_min) +
         0.5 * pb.Weight(i) * pb.EpsGamma() * rho2 / (h * h);
  }
  return s;
}

std::vector<TargetMetrics> EvaluateTargets(const PositioningProblem& pb, const Vec3& p) {
  std::vector<TargetMetrics> out(pb.size());
  for (std::size_t i = 0; i < pb.size(); ++i) {
    const Vec3 d = p - pb.targets[i];
    out[i].distance_m = d.norm();
    out[i].optical_range = out[i].distance_m / pb.focal_m[i];
    out[i].verticality_rad = std::atan2(std::hypot(d.x(), d.y()), d.z());
    out[i].j = TargetIndex(pb, i, p);
  }
  return out;
}

MetricsSummary Summarise(const std::vector<TargetMetrics>& v) {
  MetricsSummary s;
  if (v.empty()) return s;
  s.max_optical_range = s.max_verticality_rad = s.max_j = -std::numeric_limits<double>::infinity();
  for (const auto& m : v) {
    s.mean_optical_range += m.optical_range;
    s.mean_verticality_rad += m.verticality_rad;
    s.mean_j += m.j;
    s.max_optical_range = std::max(s.max_optical_range, m.optical_range);
    s.max_verticality_rad = std::max(s.max_verticality_rad, m.verticality_rad);
    s.max_j = std::max(s.max_j, m.j);
  }
  const double n = static_cast<double>(v.size());
  s.mean_optical_range /= n;
  s.mean_verticality_rad /= n;
  s.mean_j /= n;
  return s;
}

// ---------------------------------------------------------------------------------------------
// Strategies

std::string_view StrategyName(Strategy s) {
  switch (s) {
    case Strategy::kNaiveUniform: return "naive-uniform";
    case Strategy::kNaiveConvexHull: return "naive-hull";
    case Strategy::kAnalytic: return "analytic";
    case Strategy::kOptUniform: return "opt-uniform";
    case Strategy::kOptMinMax: return "opt-minmax";
  }
  return "unknown";
}

bool ParseStrategy(std::string_view name, Strategy* s) {
  for (Strategy c : {Strategy::kNaiveUniform, Strategy::kNaiveConvexHull, Strategy::kAnalytic,
                     Strategy::kOptUniform, Strategy::kOptMinMax}) {
    if (name == StrategyName(c)) {
      *s = c;
      return true;
    }
  }
  return false;
}

Vec2 TargetCentroid(const std::vector<Vec3>& targets) {
  Vec2 c = Vec2::Zero();
  for (const auto& t : targets) c += t.head<2>();
  return targets.empty() ? c : Vec2(c / static_cast<double>(targets.size()));
}

std::vector<Vec2> ConvexHull(std::vector<Vec2> pts) {
  // Andrew's monotone chain.
  std::sort(pts.begin(), pts.end(), [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  auto cross = [](const Vec2& o, const Vec2& a, const Vec2& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Vec2> h(2 * pts.size());
  std::size_t k = 0;
  for (const auto& p : pts) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p) <= 0) --k;
    h[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  h.resize(k - 1);
  return h;
}

Vec2 HullCentroid(const std::vector<Vec3>& targets) {
  std::vector<Vec2> pts;
  pts.reserve(targets.size());
  for (const auto& t : targets) pts.push_back(t.head<2>());
  const std::vector<Vec2> h = ConvexHull(pts);
  if (h.empty()) return Vec2::Zero();
  if (h.size() == 1) return h[0];
  // Shoelace centroid relative to h[0] to avoid cancellation far from the origin.
  double area2 = 0.0;
  Vec2 acc = Vec2::Zero();
  for (std::size_t i = 1; i + 1 < h.size(); ++i) {
    const Vec2 a = h[i] - h[0], b = h[i + 1] - h[0];
    const double cr = a.x() * b.y() - a.y() * b.x();
    area2 += cr;
    acc += cr * (a + b) / 3.0;
  }
  double extent = 0.0;
  for (const auto& p : h) extent = std::max(extent, (p - h[0]).norm());
  if (h.size() == 2 || std::abs(area2) <= 1e-12 * extent * extent) {
    // Collinear: the hull is a segment; its centroid is the midpoint of the extreme points.
    Vec2 lo = pts[0], hi = pts[0];
    for (const auto& p : pts) {
      if (p.x() < lo.x() || (p.x() == lo.x() && p.y() < lo.y())) lo = p;
      if (p.x() > hi.x() || (p.x() == hi.x() && p.y() > hi.y())) hi = p;
    }
    return 0.5 * (lo + hi);
  }
  return h[0] + acc / area2;
}

namespace {

double MeanTargetZ(const PositioningProblem& pb) {
  double z = 0.0;
  for (const auto& t : pb.targets) z += t.z();
  return z / static_cast<double>(pb.size());
}

// Polynomial helpers on coefficient vectors, index = power.
using Poly = std::vector<double>;
Poly Mul(const Poly& a, const Poly& b) {
  Poly r(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) r[i + j] += a[i] * b[j];
  return r;
}
Poly Add(Poly a, const Poly& b, double k = 1.0) {
  if (a.size() < b.size()) a.resize(b.size(), 0.0);
  for (std::size_t i = 0; i < b.size(); ++i) a[i] += k * b[i];
  return a;
}
double Eval(const Poly& p, double x) {
  double r = 0.0;
  for (std::size_t i = p.size(); i-- > 0;) r = r * x + p[i];
  return r;
}

}  // namespace

Vec2 AnalyticGroundPoint(const PositioningProblem& pb, double z) {
  const double h = z - MeanTargetZ(pb);
  const double u = 1.0 / (h * h);
  double sa = 0.0;
  Vec2 acc = Vec2::Zero();
  for (std::size_t i = 0; i < pb.size(); ++i) {
    const double a = pb.DistanceCoefficient(i) + pb.Weight(i) * pb.EpsGamma() * u;  // eq. (A5)-(A6)
    sa += a;
    acc += a * pb.targets[i].head<2>();
  }
  return acc / sa;
}

core::Status AnalyticUnconstrained(const PositioningProblem& pb, Vec3* out) {
  const double zbar = MeanTargetZ(pb);
  double a0 = 0, a1 = 0, bx0 = 0, bx1 = 0, by0 = 0, by1 = 0, qw = 0;
  // Centre the coordinates: the moments below then stay of the order of the spread, which keeps
  // the quartic's coefficients well conditioned for targets far from the origin.
  const Vec2 origin = TargetCentroid(pb.targets);
  for (std::size_t i = 0; i < pb.size(); ++i) {
    const double c = pb.DistanceCoefficient(i);
    const double w = pb.Weight(i) * pb.EpsGamma();
    const Vec2 t = pb.targets[i].head<2>() - origin;
    a0 += c;
    a1 += w;
    bx0 += c * t.x();
    bx1 += w * t.x();
    by0 += c * t.y();
    by1 += w * t.y();
    qw += w * t.squaredNorm();
  }
  const double wsum = a1, sxw = bx1, syw = by1, csum = a0;
  // sum_i w_i rho_i^2 at the weighted average (x, y) = B/A, multiplied by A^2:
  // P(u) = W (Bx^2 + By^2) - 2 A (Bx Sxw + By Syw) + Qw A^2, quadratic in u.
  const Poly A{a0, a1}, Bx{bx0, bx1}, By{by0, by1};
  Poly P = Add(Mul(Bx, Bx), Mul(By, By));
  for (double& c : P) c *= wsum;
  P = Add(P, Mul(A, Add(Poly{}, Add(Poly{bx0 * sxw, bx1 * sxw}, Poly{by0 * syw, by1 * syw}))), -2.0);
  P = Add(P, Mul(A, A), qw);
  // dJ'/dh = 0  <=>  C h^4 = sum w_i rho_i^2  <=>  u^2 P(u) - C A(u)^2 = 0 with u = 1/h^2 (A7).
  Poly F = Add(Mul(Poly{0, 0, 1}, P), Mul(A, A), -csum);
  const double p2 = P.size() > 2 ? P[2] : 0.0;
  if (!(p2 > 1e-14 * wsum * wsum * (qw / wsum + 1.0))) {
    // No horizontal spread: J' decreases all the way to h -> 0 above the (single) ground point.
    const Vec2 g = Vec2(bx1, by1) / wsum + origin;
    *out = Vec3(g.x(), g.y(), zbar);
    return core::Status::Ok();
  }
  // Solve in a scaled variable u = s * v with s the curvature-free guess 1/h0^2,
  // h0^4 = sum w rho^2 / C at the plain weighted centre, so that the roots are O(1).
  const double spread = std::max(qw - (sxw * sxw + syw * syw) / wsum, 1e-300);
  const double s = std::sqrt(csum / spread);
  Poly G(F.size());
  double scale = 1.0;
  for (std::size_t k = 0; k < F.size(); ++k, scale *= s) G[k] = F[k] * scale;
  while (G.size() > 1 && G.back() == 0.0) G.pop_back();
  const std::size_t deg = G.size() - 1;
  if (deg < 1) return Fail(ErrorCode::kNumericalFailure);
  Eigen::MatrixXd comp = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(deg), static_cast<Eigen::Index>(deg));
  for (std::size_t k = 0; k < deg; ++k) comp(0, static_cast<Eigen::Index>(k)) = -G[deg - 1 - k] / G[deg];
  for (std::size_t k = 1; k < deg; ++k) comp(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(k - 1)) = 1.0;
  Eigen::EigenSolver<Eigen::MatrixXd> es(comp, false);
  if (es.info() != Eigen::Success) return Fail(ErrorCode::kNumericalFailure);
  Poly dG(deg);
  for (std::size_t k = 1; k <= deg; ++k) dG[k - 1] = static_cast<double>(k) * G[k];
  double best_j = std::numeric_limits<double>::infinity();
  bool found = false;
  for (Eigen::Index k = 0; k < es.eigenvalues().size(); ++k) {
    const std::complex<double> r = es.eigenvalues()[k];
    if (std::abs(r.imag()) > 1e-6 * std::max(1.0, std::abs(r.real())) || !(r.real() > 0.0)) continue;
    double v = r.real();
    for (int it = 0; it < 5; ++it) {  // Newton polish of the companion-matrix root
      const double d = Eval(dG, v);
      if (d == 0.0) break;
      v -= Eval(G, v) / d;
    }
    if (!(v > 0.0) || !std::isfinite(v)) continue;
    const double h = 1.0 / std::sqrt(v * s);
    const Vec2 g = AnalyticGroundPoint(pb, zbar + h);
    const Vec3 p(g.x(), g.y(), zbar + h);
    const double j = ApproximateIndex(pb, p);
    if (j < best_j) {
      best_j = j;
      *out = p;
      found = true;
    }
  }
  return found ? core::Status::Ok() : Fail(ErrorCode::kNumericalFailure, "no real root of the quartic in range");
}

namespace {

// Constrained optimum of the approximate index: J' is convex (quadratic-over-linear plus a
// quadratic), so minimising out (x, y) leaves a convex function of z and the constrained
// altitude is the clamped unconstrained one.
core::Status AnalyticClamped(const PositioningProblem& pb, Vec3* p) {
  Vec3 u;
  const core::Status s = AnalyticUnconstrained(pb, &u);
  if (s != ErrorCode::kOk) return s;
  const double z = std::clamp(u.z(), pb.h_min, pb.h_max);
  const Vec2 g = AnalyticGroundPoint(pb, z);
  *p = Vec3(g.x(), g.y(), z);
  return p->allFinite() ? core::Status::Ok() : Fail(ErrorCode::kNumericalFailure, "clamped position not finite");
}

}  // namespace

PositioningResult SolvePositioning(const PositioningProblem& pb, Strategy strategy,
                                   const SolveOptions& options) {
  PositioningResult r;
  std::string why;
  if (!pb.IsValid(&why)) {
    r.status = ErrorCode::kInvalidInput;
    r.message = why;
    return r;
  }
  const double h_mean = 0.5 * (pb.h_min + pb.h_max);
  auto finish_closed_form = [&](const Vec3& p) {
    r.position = p;
    r.index = UniformIndex(pb, p);
    r.status = std::isfinite(r.index) ? ErrorCode::kOk : ErrorCode::kNumericalFailure;
    return r;
  };
  switch (strategy) {
    case Strategy::kNaiveUniform: {
      const Vec2 c = TargetCentroid(pb.targets);
      return finish_closed_form(Vec3(c.x(), c.y(), h_mean));
    }
    case Strategy::kNaiveConvexHull: {
      const Vec2 c = HullCentroid(pb.targets);
      return finish_closed_form(Vec3(c.x(), c.y(), h_mean));
    }
    case Strategy::kAnalytic: {
      Vec3 p;
      const core::Status s = AnalyticClamped(pb, &p);
      if (s != ErrorCode::kOk) {
        r.status = CodeOf(s);
        r.message = "approximate-index quartic has no positive root";
        return r;
      }
      return finish_closed_form(p);
    }
    case Strategy::kOptUniform:
    case Strategy::kOptMinMax: {
      Vec3 start;
      if (options.initial_guess) {
        start = *options.initial_guess;
        if (!start.allFinite()) {
          r.status = ErrorCode::kInvalidInput;
          r.message = "initial_guess is not finite";
          return r;
        }
      } else {
        Vec3 a;
        if (AnalyticClamped(pb, &a) != ErrorCode::kOk) {
          const Vec2 c = TargetCentroid(pb.targets);
          a = Vec3(c.x(), c.y(), h_mean);
        }
        start = a;
        if (strategy == Strategy::kOptMinMax) start.head<2>() = HullCentroid(pb.targets);
      }
      start.z() = std::clamp(start.z(), pb.h_min, pb.h_max);
      return strategy == Strategy::kOptUniform ? internal::SolveOptUniform(pb, start, options)
                                               : internal::SolveOptMinMax(pb, start, options);
    }
  }
  r.status = ErrorCode::kInvalidInput;
  r.message = "unknown strategy";
  return r;
}

namespace internal {

Vec3 TargetIndexGradient(const PositioningProblem& pb, std::size_t i, const Vec3& p) {
  const Vec3 d = p - pb.targets[i];
  const double h = d.z();
  const double dist = d.norm();
  const double rho2 = d.x() * d.x() + d.y() * d.y();
  const double c = pb.DistanceCoefficient(i);
  const double w = pb.Weight(i) * pb.EpsGamma();
  Vec3 g = c * (dist - pb.h_min) / dist * d;
  g += w * Vec3(d.x() / (h * h), d.y() / (h * h), -rho2 / (h * h * h));
  return g;
}

}  // namespace internal

}  // namespace swarmtrack::chameleon
