#include "swarmtrack/videography/mpc.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <type_traits>

#include "swarmtrack/core/clock.h"

namespace swarmtrack::videography {

namespace {

bool Fail(std::string* why, const std::string& text) {
  if (why != nullptr) *why = text;
  return false;
}
bool Finite(double v) { return std::isfinite(v); }
std::string Range(const char* field, double lo, double hi, double got) {
  std::ostringstream s;
  s << field << ": must be in [" << lo << ", " << hi << "] (got " << got << ")";
  return s.str();
}

// Jets of this many derivatives: N = 20 steps with a knot every 2 steps (11 knots x 6 inputs) in
// one pass; more unknowns take ceil(unknowns / 66) passes of the functor.
constexpr int kStride = 66;

// Knots of the piecewise-linear inputs: knot j at step j s, K = ceil((N - 1) / s) + 1 of them.
int KnotCount(int horizon, int s) { return (horizon - 1 + s - 1) / s + 1; }

// max(0, x) on doubles and jets (the derivative is that of x where x > 0, else 0).
template <typename T>
T Hinge(const T& x) {
  return x > T(0.0) ? x : T(0.0);
}
// |v| with a floor that keeps the derivative finite at 0.
template <typename T>
T SafeNorm(const T& x, const T& y, const T& z) {
  using std::sqrt;
  return sqrt(x * x + y * y + z * z + T(1e-12));
}

// Per obstacle: M = diag(1/a) R^T and the centre (the unit-coordinate map), and the clearance level.
struct ObstacleMap {
  Eigen::Matrix3d m;
  Vec3 centre;
  double clear_level;  // 1 + margin / min(a)
};

// The rows of a step, in this order (n_o obstacles, n_d other drones): image 3, scale 1, angle 3,
// occlusion n_o, reference 3, inputs 4, input change 4, speed 1, altitude 1 (below the band or
// above it: one hinge, as only one can act), clearance n_o, collision n_d.
int FullRowsPerStep(std::size_t obstacles, std::size_t others) {
  return 20 + 2 * static_cast<int>(obstacles) + static_cast<int>(others);
}

class HorizonCost {
 public:
  // `knots`: the unknowns are the input knots (the solver), and the rows linear in them (the
  // inputs and their changes, 8 per step) are replaced by their exact square-root form (below);
  // else per-step inputs and every row as written (MpcCost, the independent check).
  HorizonCost(const MpcParams& p, const MpcRequest& r, bool knots = true) : p_(p), r_(r), compress_(knots) {
    if (r.obstacles != nullptr) {
      for (const Ellipsoid& o : *r.obstacles) {
        ObstacleMap om;
        om.m = o.semi_axes.cwiseInverse().asDiagonal() * o.rotation.transpose();
        om.centre = o.centre;
        om.clear_level = 1.0 + p.obstacle_margin_m / o.semi_axes.minCoeff();
        maps_.push_back(om);
      }
    }
    for (const MpcStepReference& s : r.steps) {
      Vec3 d(s.shot.cx, s.shot.cy, 1.0);
      desired_image_.push_back(d.normalized());
      alpha_.push_back(DesiredDirection(s.shot, s.target_heading_rad));
    }
    // Rows whose weight is zero for this request (a shot's terms between shots, the reference
    // path during a shot, any zero weight) are identically zero: they are left out, which saves
    // a fifth of the rows Ceres' evaluation checks, copies and squares (J^T J) per iteration.
    full_ = FullRowsPerStep(maps_.size(), r_.others.size());
    scratch_.resize(static_cast<std::size_t>(full_));
    first_.push_back(0);
    std::vector<double> w(static_cast<std::size_t>(full_));
    std::vector<MpcTerm> terms;
    for (int k = 0; k < p_.horizon; ++k) {
      RowWeights(k, w.data(), &terms);
      for (int i = 0; i < full_; ++i) {
        if (w[static_cast<std::size_t>(i)] == 0.0) continue;
        keep_.push_back(i);
        rows_.push_back({k, terms[static_cast<std::size_t>(i)]});
      }
      first_.push_back(static_cast<int>(keep_.size()));
    }
    if (compress_) CompressLinearRows();
  }
  /// Rows of the whole horizon: the steps' rows, then (compressed) K per input of the first four
  /// and one constant row.
  int residuals() const { return first_.back() + (compress_ ? 4 * knots_ + 1 : 0); }
  int knot_count() const { return knots_; }
  /// The compressed linear rows: residual = r_i z_i + d_i for input i (z_i its K knot values).
  const Eigen::MatrixXd& linear_r(int i) const { return lin_r_[static_cast<std::size_t>(i)]; }
  /// Rows of the full layout of one step (what StepResiduals writes).
  int full_per_step() const { return full_; }
  /// Step k's rows are [first(k), first(k + 1)); row i of them is full-layout row kept(first(k) + i).
  int first(int k) const { return first_[static_cast<std::size_t>(k)]; }
  int kept(int i) const { return keep_[static_cast<std::size_t>(i)]; }
  const std::vector<MpcRowInfo>& rows() const { return rows_; }

  /// Residuals of the knots `knots` (K x 6).
  template <typename T>
  bool Evaluate(const T* knots, T* out) const {
    const int s = p_.input_knot_steps;
    EvaluateWith(
        [&](int k, T* uk) {
          const int j = k / s;
          const int rem = k - j * s;
          const T* a = knots + kDroneInputs * j;
          if (rem == 0) {
            for (int i = 0; i < kDroneInputs; ++i) uk[i] = a[i];
            return;
          }
          const double f = static_cast<double>(rem) / s;
          const T* b = a + kDroneInputs;
          for (int i = 0; i < kDroneInputs; ++i) uk[i] = (1.0 - f) * a[i] + f * b[i];
        },
        out);
    LinearRows(knots, out);
    return true;
  }
  /// The compressed linear rows (after the steps' rows), on doubles or jets.
  template <typename T>
  void LinearRows(const T* knots, T* out) const {
    int o = first_.back();
    for (int i = 0; i < 4; ++i) {
      const Eigen::MatrixXd& rm = lin_r_[static_cast<std::size_t>(i)];
      const Eigen::VectorXd& d = lin_d_[static_cast<std::size_t>(i)];
      for (int row = 0; row < knots_; ++row) {
        T v(d[row]);
        for (int c = row; c < knots_; ++c) v += rm(row, c) * knots[kDroneInputs * c + i];  // upper triangular
        out[o++] = v;
      }
    }
    out[o] = T(lin_const_);
  }
  /// Residuals of per-step inputs (N x 6).
  bool EvaluateSteps(const double* u, double* out) const {
    return EvaluateWith(
        [&](int k, double* uk) {
          for (int i = 0; i < kDroneInputs; ++i) uk[i] = u[kDroneInputs * k + i];
        },
        out);
  }

  template <typename T, typename Input>
  bool EvaluateWith(const Input& input, T* out) const {
    T x[kDroneStates];
    for (int i = 0; i < kDroneStates; ++i) x[i] = T(r_.x0[static_cast<std::size_t>(i)]);
    T prev[4];
    for (int i = 0; i < 4; ++i) prev[i] = T(r_.u_prev[static_cast<std::size_t>(i)]);
    std::vector<T> local;
    T* full = nullptr;
    if constexpr (std::is_same_v<T, double>) {
      full = scratch_.data();  // the solver's residual-only evaluations: no allocation
    } else {
      local.resize(static_cast<std::size_t>(full_));
      full = local.data();
    }
    for (int k = 0; k < p_.horizon; ++k) {
      T uk[kDroneInputs];
      input(k, uk);
      T next[kDroneStates];
      DroneStep(p_.model, x, uk, p_.dt_s, next);
      for (int i = 0; i < kDroneStates; ++i) x[i] = next[i];
      StepResiduals(k, x, uk, prev, full);
      for (int i = first(k); i < first(k + 1); ++i) out[i] = full[static_cast<std::size_t>(kept(i))];
      for (int i = 0; i < 4; ++i) prev[i] = uk[i];
    }
    return true;
  }

  /// The full-layout rows of step k (full_per_step of them) from the state after the step `x`
  /// (x_{k+1}), the step's input `uk` and the previous step's first four inputs `prev`. On doubles
  /// (the cost) and on jets seeded with (x, u, prev) (the per-step derivatives the Jacobian is
  /// chained from). Each row is its RowWeights weight times its term.
  template <typename T>
  void StepResiduals(int k, const T* x, const T* uk, const T* prev, T* out) const {
    const MpcWeights& w = p_.weights;
    const double hmin = p_.model.min_altitude_m, hmax = p_.model.max_altitude_m;
    int o = 0;
    const auto ks = static_cast<std::size_t>(k);
    const MpcStepReference& s = r_.steps[ks];
    const double f = k + 1 == p_.horizon ? w.terminal_factor : 1.0;
    const T tgt[3] = {T(s.target.x()), T(s.target.y()), T(s.target.z())};
    // c_image: camera frame with this step's gimbal angles.
    T rc[3];
    CameraFrameVector(x, x[5], uk[4], uk[5], tgt, rc);
    const T nc = SafeNorm(rc[0], rc[1], rc[2]);
    for (int i = 0; i < 3; ++i) out[o++] = f * w.image * (T(desired_image_[ks][i]) - rc[i] / nc);
    const T rw[3] = {tgt[0] - x[0], tgt[1] - x[1], tgt[2] - x[2]};
    const T nw = SafeNorm(rw[0], rw[1], rw[2]);
    const double shot_w = s.in_shot ? f : 0.0, ref_w = s.in_shot ? 0.0 : f;
    out[o++] = shot_w * w.scale * (nw - T(s.shot.rho_m));
    for (int i = 0; i < 3; ++i) out[o++] = shot_w * w.angle * (-rw[i] / nw - T(alpha_[ks][i]));
    for (const ObstacleMap& m : maps_) {
      out[o++] = s.in_shot ? shot_w * w.occlusion * Hinge(OcclusionDvT(m, x, tgt)) : T(0.0);
    }
    for (int i = 0; i < 3; ++i) out[o++] = ref_w * w.reference * (T(s.reference[i]) - x[i]);
    const double wu[4] = {w.tilt, w.tilt, w.yaw_rate, w.vz};
    for (int i = 0; i < 4; ++i) out[o++] = wu[i] * uk[i];
    for (int i = 0; i < 4; ++i) out[o++] = w.input_change * (uk[i] - prev[i]);
    using std::sqrt;
    const T speed = sqrt(x[3] * x[3] + x[4] * x[4] + T(1e-12));
    out[o++] = w.speed_limit * Hinge(speed - T(p_.model.max_speed_mps));
    out[o++] = w.altitude * (Hinge(T(hmin) - x[2]) + Hinge(x[2] - T(hmax)));
    for (const ObstacleMap& m : maps_) {
      T e[3];
      for (int i = 0; i < 3; ++i) {
        e[i] = m.m(i, 0) * (x[0] - T(m.centre.x())) + m.m(i, 1) * (x[1] - T(m.centre.y())) +
               m.m(i, 2) * (x[2] - T(m.centre.z()));
      }
      out[o++] = w.obstacle * Hinge(T(m.clear_level) - SafeNorm(e[0], e[1], e[2]));
    }
    for (const std::vector<Vec3>& other : r_.others) {
      const Vec3& q = other[ks];
      const T d = SafeNorm(x[0] - T(q.x()), x[1] - T(q.y()), x[2] - T(q.z()));
      out[o++] = w.collision * Hinge(T(p_.safety_radius_m) - d);
    }
  }

  const MpcParams& params() const { return p_; }
  const MpcRequest& request() const { return r_; }

  /// For the full-layout rows that are linear in the first four inputs (the inputs and their
  /// changes): which input, ∂r/∂u_k[input] and ∂r/∂u_{k-1}[input]. False for the other rows
  /// (which do not depend on u_k[0..3] or u_{k-1}).
  bool LinearInputRow(int full_row, int* input, double* du, double* dprev) const {
    const MpcWeights& w = p_.weights;
    const int base = 10 + static_cast<int>(maps_.size());  // after image, scale, angle, occlusion, reference
    const int i = full_row - base;
    if (compress_ || i < 0 || i >= 8) return false;
    const double wu[4] = {w.tilt, w.tilt, w.yaw_rate, w.vz};
    *input = i % 4;
    *du = i < 4 ? wu[i] : w.input_change;
    *dprev = i < 4 ? 0.0 : -w.input_change;
    return true;
  }

 private:
  // The weight of each full-layout row of step k, as StepResiduals applies it, and its term.
  void RowWeights(int k, double* out, std::vector<MpcTerm>* terms) const {
    const MpcWeights& w = p_.weights;
    const MpcStepReference& s = r_.steps[static_cast<std::size_t>(k)];
    const double f = k + 1 == p_.horizon ? w.terminal_factor : 1.0;
    const double shot_w = s.in_shot ? f : 0.0, ref_w = s.in_shot ? 0.0 : f;
    terms->clear();
    int o = 0;
    const auto put = [&](int count, double weight, MpcTerm term) {
      for (int i = 0; i < count; ++i) {
        out[o++] = weight;
        terms->push_back(term);
      }
    };
    const int n_o = static_cast<int>(maps_.size()), n_d = static_cast<int>(r_.others.size());
    put(3, f * w.image, MpcTerm::kImage);
    put(1, shot_w * w.scale, MpcTerm::kScale);
    put(3, shot_w * w.angle, MpcTerm::kAngle);
    put(n_o, shot_w * w.occlusion, MpcTerm::kOcclusion);
    put(3, ref_w * w.reference, MpcTerm::kReference);
    const double lin = compress_ ? 0.0 : 1.0;  // compressed: left out here, added by CompressLinearRows
    put(2, lin * w.tilt, MpcTerm::kInput);
    put(1, lin * w.yaw_rate, MpcTerm::kInput);
    put(1, lin * w.vz, MpcTerm::kInput);
    put(4, lin * w.input_change, MpcTerm::kInputChange);
    put(1, w.speed_limit, MpcTerm::kSpeed);
    put(1, w.altitude, MpcTerm::kAltitude);
    put(n_o, w.obstacle, MpcTerm::kClearance);
    put(n_d, w.collision, MpcTerm::kCollision);
  }

  // The rows linear in the knots, for each of the first four inputs i: w_i u_k and w_c (u_k -
  // u_{k-1}) for k = 0..N-1 (u_{-1} = u_prev), i.e. M_i z_i + c_i with M_i (2N x K) constant and
  // c_i from u_prev. With M_i = Q [R; 0] (Householder QR), |M_i z + c_i|² = |R z + d_i|² + e_i with
  // [d_i; tail] = Q^T c_i and e_i = |tail|²: exactly the same cost and Gauss-Newton model in K rows
  // instead of 2N (and one constant row holds Σ e_i), so 4K + 1 rows replace 8N (45 for 160 at
  // N = 20): Ceres' per-iteration work (checks, copies, J^T J) is proportional to the rows.
  void CompressLinearRows() {
    const MpcWeights& w = p_.weights;
    const int n = p_.horizon, ks = p_.input_knot_steps;
    knots_ = KnotCount(n, ks);
    const double wu[4] = {w.tilt, w.tilt, w.yaw_rate, w.vz};
    lin_const_ = 0.0;
    const Eigen::Index rows = Eigen::Index{2} * n;
    for (int i = 0; i < 4; ++i) {
      Eigen::MatrixXd m = Eigen::MatrixXd::Zero(rows, knots_);
      Eigen::VectorXd c = Eigen::VectorXd::Zero(rows);
      // u_k = ga z[ja] + fb z[jb], as the solver interpolates.
      const auto put = [&](int row, int k, double scale) {
        const int ja = k / ks, rem = k - ja * ks;
        const double fb = static_cast<double>(rem) / ks;
        if (rem == 0) {
          m(row, ja) += scale;
        } else {
          m(row, ja) += scale * (1.0 - fb);
          m(row, std::min(ja + 1, knots_ - 1)) += scale * fb;
        }
      };
      for (int k = 0; k < n; ++k) {
        put(k, k, wu[i]);
        put(n + k, k, w.input_change);
        if (k > 0) {
          put(n + k, k - 1, -w.input_change);
        } else {
          c[n] = -w.input_change * r_.u_prev[static_cast<std::size_t>(i)];
        }
      }
      const Eigen::HouseholderQR<Eigen::MatrixXd> qr(m);
      const Eigen::VectorXd qc = qr.householderQ().transpose() * c;
      lin_r_.push_back(qr.matrixQR().topRows(knots_).triangularView<Eigen::Upper>());
      lin_d_.push_back(qc.head(knots_));
      lin_const_ += qc.tail(rows - knots_).squaredNorm();
      for (int row = 0; row < knots_; ++row) rows_.push_back({-1, MpcTerm::kInput});
    }
    lin_const_ = std::sqrt(lin_const_);
    rows_.push_back({-1, MpcTerm::kInput});
  }

  // The paper's d_v (shot.cc: OcclusionDv) on jets: a = r_co^o, b = r_ct^o in unit coordinates.
  template <typename T>
  static T OcclusionDvT(const ObstacleMap& m, const T* cam, const T* tgt) {
    using std::sqrt;
    T a[3], b[3];
    for (int i = 0; i < 3; ++i) {
      a[i] = m.m(i, 0) * (T(m.centre.x()) - cam[0]) + m.m(i, 1) * (T(m.centre.y()) - cam[1]) +
             m.m(i, 2) * (T(m.centre.z()) - cam[2]);
      b[i] = m.m(i, 0) * (tgt[0] - cam[0]) + m.m(i, 1) * (tgt[1] - cam[1]) + m.m(i, 2) * (tgt[2] - cam[2]);
    }
    const T na2 = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
    if (na2 <= T(1.0)) return T(1.0);  // camera inside: no cone (the clearance slack acts)
    const T na = sqrt(na2);
    const T ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    if (!(ab / na > na - T(1.0))) return T(0.0);  // the guard: target nearer than the obstacle
    const T perp2 = b[0] * b[0] + b[1] * b[1] + b[2] * b[2] - ab * ab / na2;
    const T perp = perp2 > T(1e-12) ? sqrt(perp2) : T(0.0);
    return ab / sqrt(na2 * na2 - na2) - perp;
  }

  const MpcParams& p_;
  const MpcRequest& r_;
  std::vector<ObstacleMap> maps_;
  std::vector<Vec3> desired_image_, alpha_;
  int full_ = 0;
  std::vector<int> first_, keep_;
  std::vector<MpcRowInfo> rows_;
  bool compress_ = true;
  int knots_ = 0;
  std::vector<Eigen::MatrixXd> lin_r_;
  std::vector<Eigen::VectorXd> lin_d_;
  double lin_const_ = 0.0;               // sqrt(Σ e_i)
  mutable std::vector<double> scratch_;  // one step's full-layout rows (double evaluations)
};

// The cost's Jacobian by automatic differentiation over the whole horizon: jets of kStride
// derivatives (ceil(6K / kStride) passes), in scratch kept between evaluations. What the solver
// used before the chained Jacobian below (~5x slower); kept as the reference the tests hold the
// chained one to (MpcLinearize).
class HorizonAutodiff {
 public:
  using J = ceres::Jet<double, kStride>;
  HorizonAutodiff(const HorizonCost& cost, int n_params) : cost_(cost), n_(n_params) {
    x_.resize(static_cast<std::size_t>(n_params));
    r_.resize(static_cast<std::size_t>(cost_.residuals()));
  }
  bool Evaluate(const double* params, double* residuals, double* jacobian) const {
    const int m = cost_.residuals();
    for (int start = 0; start < n_; start += kStride) {
      for (int i = 0; i < n_; ++i) {
        J& xi = x_[static_cast<std::size_t>(i)];
        xi.a = params[i];
        xi.v.setZero();
        if (i >= start && i < start + kStride) xi.v[i - start] = 1.0;
      }
      if (!cost_.Evaluate(x_.data(), r_.data())) return false;
      const int width = std::min(kStride, n_ - start);
      for (int row = 0; row < m; ++row) {
        const J& ri = r_[static_cast<std::size_t>(row)];
        if (start == 0) residuals[row] = ri.a;
        double* jrow = jacobian + static_cast<std::ptrdiff_t>(row) * n_ + start;
        for (int c = 0; c < width; ++c) jrow[c] = ri.v[c];
      }
    }
    return true;
  }

 private:
  const HorizonCost& cost_;
  int n_;
  mutable std::vector<J> x_, r_;
};

// The cost's Jacobian with respect to the knots, chained step by step (single shooting's
// structure): per step, jets of 16 derivatives seeded with (x_k, u_k) give the model's A_k =
// ∂x_{k+1}/∂x_k and B_k = ∂x_{k+1}/∂u_k, and jets seeded with (x_{k+1}, u_k, u_{k-1}[0..3]) give
// the step's residual derivatives; the state's sensitivity to the knots S_{k+1} = A_k S_k + B_k G_k
// (G_k = ∂u_k/∂knots: two interpolation weights) carries them to the knots, and only the columns of
// the knots up to step k's are touched (the rest of a row is zero: the future does not act on the
// past). The same residual functions as the cost (HorizonCost::StepResiduals), so the values are
// the doubles' bit for bit; the derivatives agree with HorizonAutodiff to rounding (tested). 16
// instead of 66 derivatives per operation, half the columns, and the sparsity of A_k and of each
// row's ∂r/∂x (most terms see the position only) skipped.
class HorizonChained {
 public:
  // Jet slots: the state after the step (6) and the gimbal angles (2), the only inputs the
  // nonlinear terms see; the rows linear in u_k[0..3] and u_{k-1} get their constant derivatives
  // from HorizonCost::LinearInputRow, and the model's from DroneStepJacobian.
  using J = ceres::Jet<double, kDroneStates + 2>;
  static constexpr int kGimbal = kDroneStates;
  HorizonChained(const HorizonCost& cost, int n_params)
      : cost_(cost),
        n_(n_params),
        full_(static_cast<std::size_t>(cost.full_per_step())),
        linear_(full_.size()),
        s_(static_cast<std::size_t>(kDroneStates * n_params)),
        t_(s_.size()) {
    for (std::size_t i = 0; i < full_.size(); ++i) {
      Linear& l = linear_[i];
      l.is = cost.LinearInputRow(static_cast<int>(i), &l.input, &l.du, &l.dprev);
    }
  }

  bool Evaluate(const double* knots, double* residuals, double* jacobian) const {
    const MpcParams& p = cost_.params();
    const MpcRequest& r = cost_.request();
    const int ks = p.input_knot_steps;
    const int knot_count = n_ / kDroneInputs;
    double x[kDroneStates];
    for (int i = 0; i < kDroneStates; ++i) x[i] = r.x0[static_cast<std::size_t>(i)];
    double prev[4];
    for (int i = 0; i < 4; ++i) prev[i] = r.u_prev[static_cast<std::size_t>(i)];
    // u_{k-1} as knot weights (pja, pfa), (pjb, pfb); none before step 0 (u_prev is data).
    int pja = -1, pjb = -1;
    double pfa = 0.0, pfb = 0.0;
    // S row-major (state i's sensitivities contiguous: the row updates below are axpys).
    std::fill(s_.begin(), s_.end(), 0.0);
    const auto srow = [&](std::vector<double>& m, int i) { return m.data() + static_cast<std::ptrdiff_t>(i) * n_; };
    using Row = Eigen::Map<Eigen::VectorXd>;
    int width = 0;  // columns of S that may be non-zero
    for (int k = 0; k < p.horizon; ++k) {
      // u_k = fa knot[ja] + fb knot[jb].
      const int ja = k / ks, rem = k - ja * ks;
      const double fb = static_cast<double>(rem) / ks, fa = 1.0 - fb;
      const int jb = rem == 0 ? ja : std::min(ja + 1, knot_count - 1);
      double u[kDroneInputs];
      const double* a = knots + static_cast<std::ptrdiff_t>(kDroneInputs) * ja;
      const double* b = knots + static_cast<std::ptrdiff_t>(kDroneInputs) * jb;
      for (int i = 0; i < kDroneInputs; ++i) u[i] = rem == 0 ? a[i] : fa * a[i] + fb * b[i];
      const double ga = rem == 0 ? 1.0 : fa;  // ∂u_k/∂knot[ja] (and fb for knot[jb])

      // The model step; with the Jacobian, S_{k+1} = A_k S_k + B_k G_k over the columns in use.
      double next[kDroneStates];
      if (jacobian != nullptr) {
        double am[kDroneStates * kDroneStates], bm[kDroneStates * kDroneInputs];
        DroneStepJacobian(p.model, x, u, p.dt_s, next, am, bm);
        std::copy(s_.begin(), s_.end(), t_.begin());
        for (int row = 0; row < kDroneStates; ++row) {
          Row out(srow(s_, row), width);
          out.setZero();
          for (int i = 0; i < kDroneStates; ++i) {
            const double aij = am[row * kDroneStates + i];
            if (aij != 0.0) out += aij * Row(srow(t_, i), width);
          }
          double* o = srow(s_, row);
          for (int i = 0; i < kDroneInputs; ++i) {
            const double bij = bm[row * kDroneInputs + i];
            if (bij == 0.0) continue;
            o[kDroneInputs * ja + i] += ga * bij;
            if (rem != 0) o[kDroneInputs * jb + i] += fb * bij;
          }
        }
        width = std::min(n_, kDroneInputs * (jb + 1));
      } else {
        DroneStep(p.model, x, u, p.dt_s, next);
      }
      for (int i = 0; i < kDroneStates; ++i) x[i] = next[i];

      // The step's rows and their derivatives in (x_{k+1}, gimbal); the linear ones below.
      J xn[kDroneStates], uj[kDroneInputs], pj[4];
      for (int i = 0; i < kDroneStates; ++i) xn[i] = J(x[i], i);
      for (int i = 0; i < 4; ++i) uj[i] = J(u[i]);
      uj[4] = J(u[4], kGimbal);
      uj[5] = J(u[5], kGimbal + 1);
      for (int i = 0; i < 4; ++i) pj[i] = J(prev[i]);
      cost_.StepResiduals(k, xn, uj, pj, full_.data());
      for (int row = cost_.first(k); row < cost_.first(k + 1); ++row) {
        const int fr = cost_.kept(row);
        const J& ri = full_[static_cast<std::size_t>(fr)];
        residuals[row] = ri.a;
        if (jacobian == nullptr) continue;
        double* jr = jacobian + static_cast<std::ptrdiff_t>(row) * n_;
        std::fill(jr, jr + n_, 0.0);
        Row jrow(jr, width);
        for (int i = 0; i < kDroneStates; ++i) {
          const double d = ri.v[i];
          if (d != 0.0) jrow += d * Row(srow(s_, i), width);  // skips inactive hinges, unseen states
        }
        for (int g = 0; g < 2; ++g) {
          const double d = ri.v[kGimbal + g];
          if (d == 0.0) continue;
          jr[kDroneInputs * ja + 4 + g] += ga * d;
          if (rem != 0) jr[kDroneInputs * jb + 4 + g] += fb * d;
        }
        const Linear& l = linear_[static_cast<std::size_t>(fr)];
        if (l.is) {
          jr[kDroneInputs * ja + l.input] += ga * l.du;
          if (rem != 0) jr[kDroneInputs * jb + l.input] += fb * l.du;
          if (pja >= 0 && l.dprev != 0.0) {
            jr[kDroneInputs * pja + l.input] += pfa * l.dprev;
            if (pjb != pja) jr[kDroneInputs * pjb + l.input] += pfb * l.dprev;
          }
        }
      }
      for (int i = 0; i < 4; ++i) prev[i] = u[i];
      pja = ja;
      pjb = jb;
      pfa = ga;
      pfb = rem == 0 ? 0.0 : fb;
    }
    // The compressed linear rows: constant derivatives R_i on input i's knots.
    cost_.LinearRows(knots, residuals);
    if (jacobian != nullptr) {
      const int kc = cost_.knot_count();
      int row = cost_.first(p.horizon);
      for (int i = 0; i < 4; ++i) {
        const Eigen::MatrixXd& rm = cost_.linear_r(i);
        for (int q = 0; q < kc; ++q, ++row) {
          double* jr = jacobian + static_cast<std::ptrdiff_t>(row) * n_;
          std::fill(jr, jr + n_, 0.0);
          for (int c = q; c < kc; ++c) jr[kDroneInputs * c + i] = rm(q, c);
        }
      }
      double* jr = jacobian + static_cast<std::ptrdiff_t>(row) * n_;
      std::fill(jr, jr + n_, 0.0);  // the constant row
    }
    return true;
  }

 private:
  struct Linear {
    bool is = false;
    int input = 0;
    double du = 0.0, dprev = 0.0;
  };
  const HorizonCost& cost_;
  int n_;
  mutable std::vector<J> full_;        // one step's full-layout rows
  std::vector<Linear> linear_;         // per full-layout row
  mutable std::vector<double> s_, t_;  // S = ∂x/∂knots (6 x n, row-major) and its copy
};

// The cost as a Ceres cost function: one residual block over the 6K knot inputs; the Jacobian
// from HorizonChained.
class HorizonCostFunction final : public ceres::CostFunction {
 public:
  HorizonCostFunction(const MpcParams& p, const MpcRequest& r, int n_params) : cost_(p, r), chained_(cost_, n_params) {
    mutable_parameter_block_sizes()->push_back(n_params);
    set_num_residuals(cost_.residuals());
  }
  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    if (jacobians == nullptr || jacobians[0] == nullptr) return cost_.Evaluate(params[0], residuals);
    return chained_.Evaluate(params[0], residuals, jacobians[0]);
  }

 private:
  HorizonCost cost_;
  HorizonChained chained_;
};

DroneInput Hover(const DroneInput& u_prev) { return {0.0, 0.0, 0.0, 0.0, u_prev[4], u_prev[5]}; }

void Rollout(const MpcParams& p, const DroneState& x0, const std::vector<DroneInput>& u, std::vector<DroneState>* xs) {
  xs->assign(1, x0);
  for (const DroneInput& uk : u) {
    DroneState next{};
    DroneStep(p.model, xs->back().data(), uk.data(), p.dt_s, next.data());
    xs->push_back(next);
  }
}

}  // namespace

bool MpcWeights::IsValid(std::string* why) const {
  const std::pair<const char*, double> all[] = {{"image", image},
                                                {"scale", scale},
                                                {"angle", angle},
                                                {"occlusion", occlusion},
                                                {"reference", reference},
                                                {"tilt", tilt},
                                                {"yaw_rate", yaw_rate},
                                                {"vz", vz},
                                                {"input_change", input_change},
                                                {"speed_limit", speed_limit},
                                                {"altitude", altitude},
                                                {"obstacle", obstacle},
                                                {"collision", collision},
                                                {"terminal_factor", terminal_factor}};
  for (const auto& [name, v] : all) {
    if (!Finite(v) || v < 0.0 || v > 1e6) return Fail(why, std::string("weights.") + Range(name, 0, 1e6, v));
  }
  return true;
}

bool DroneModelParams::IsValid(std::string* why) const {
  if (!Finite(gravity_mps2) || gravity_mps2 <= 0 || gravity_mps2 > 100)
    return Fail(why, Range("gravity_mps2", 0, 100, gravity_mps2));
  if (!Finite(drag_per_s) || drag_per_s < 0 || drag_per_s > 100)
    return Fail(why, Range("drag_per_s", 0, 100, drag_per_s));
  if (!Finite(max_tilt_rad) || max_tilt_rad <= 0 || max_tilt_rad > DegToRad(60))
    return Fail(why, Range("max_tilt_deg", 0, 60, RadToDeg(max_tilt_rad)));
  if (!Finite(max_yaw_rate_rps) || max_yaw_rate_rps <= 0 || max_yaw_rate_rps > 20)
    return Fail(why, Range("max_yaw_rate_rps", 0, 20, max_yaw_rate_rps));
  if (!Finite(max_vz_mps) || max_vz_mps <= 0 || max_vz_mps > 20)
    return Fail(why, Range("max_vz_mps", 0, 20, max_vz_mps));
  if (!Finite(min_gimbal_tilt_rad) || !Finite(max_gimbal_tilt_rad) || min_gimbal_tilt_rad >= max_gimbal_tilt_rad ||
      min_gimbal_tilt_rad < -kPi / 2 || max_gimbal_tilt_rad > kPi / 2)
    return Fail(why, "gimbal tilt limits: need -90 <= min < max <= 90 deg (got " +
                         std::to_string(RadToDeg(min_gimbal_tilt_rad)) + ", " +
                         std::to_string(RadToDeg(max_gimbal_tilt_rad)) + ")");
  if (!Finite(max_gimbal_pan_rad) || max_gimbal_pan_rad < 0 || max_gimbal_pan_rad > kPi / 2)
    return Fail(why, Range("max_gimbal_pan_deg", 0, 90, RadToDeg(max_gimbal_pan_rad)));
  if (!Finite(max_speed_mps) || max_speed_mps <= 0 || max_speed_mps > 100)
    return Fail(why, Range("max_speed_mps", 0, 100, max_speed_mps));
  if (!Finite(min_altitude_m) || !Finite(max_altitude_m) || min_altitude_m >= max_altitude_m)
    return Fail(why, "altitude band: need min_altitude_m < max_altitude_m (got " + std::to_string(min_altitude_m) +
                         ", " + std::to_string(max_altitude_m) + ")");
  return true;
}

std::array<double, kDroneInputs> DroneModelParams::InputLower() const {
  return {-max_tilt_rad, -max_tilt_rad, -max_yaw_rate_rps, -max_vz_mps, min_gimbal_tilt_rad, -max_gimbal_pan_rad};
}
std::array<double, kDroneInputs> DroneModelParams::InputUpper() const {
  return {max_tilt_rad, max_tilt_rad, max_yaw_rate_rps, max_vz_mps, max_gimbal_tilt_rad, max_gimbal_pan_rad};
}

bool MpcParams::IsValid(std::string* why) const {
  if (horizon < 2 || horizon > 60) return Fail(why, Range("horizon", 2, 60, horizon));
  if (!Finite(dt_s) || dt_s <= 0 || dt_s > 1) return Fail(why, Range("dt_s", 0, 1, dt_s));
  if (!model.IsValid(why)) return false;
  if (!weights.IsValid(why)) return false;
  if (!Finite(obstacle_margin_m) || obstacle_margin_m < 0 || obstacle_margin_m > 100)
    return Fail(why, Range("obstacle_margin_m", 0, 100, obstacle_margin_m));
  if (!Finite(safety_radius_m) || safety_radius_m < 0 || safety_radius_m > 100)
    return Fail(why, Range("safety_radius_m", 0, 100, safety_radius_m));
  if (input_knot_steps < 1 || input_knot_steps > horizon)
    return Fail(why, Range("input_knot_steps", 1, horizon, input_knot_steps));
  if (max_iterations < 1 || max_iterations > 10000) return Fail(why, Range("max_iterations", 1, 10000, max_iterations));
  if (!Finite(max_wall_s) || max_wall_s < 0 || max_wall_s > 60)
    return Fail(why, Range("max_wall_s", 0, 60, max_wall_s));
  return true;
}

bool MpcRequest::IsValid(int horizon, std::string* why) const {
  for (std::size_t i = 0; i < x0.size(); ++i) {
    if (!Finite(x0[i])) return Fail(why, "x0[" + std::to_string(i) + "]: not finite");
  }
  for (std::size_t i = 0; i < u_prev.size(); ++i) {
    if (!Finite(u_prev[i])) return Fail(why, "u_prev[" + std::to_string(i) + "]: not finite");
  }
  if (steps.size() != static_cast<std::size_t>(horizon)) {
    return Fail(why, "steps: need " + std::to_string(horizon) + " (the horizon), got " + std::to_string(steps.size()));
  }
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const MpcStepReference& s = steps[k];
    const std::string at = "steps[" + std::to_string(k) + "].";
    std::string w;
    if (!s.shot.IsValid(&w)) return Fail(why, at + "shot." + w);
    if (!AllFinite(s.reference)) return Fail(why, at + "reference: not finite");
    if (!AllFinite(s.target)) return Fail(why, at + "target: not finite");
    if (!Finite(s.target_heading_rad)) return Fail(why, at + "target_heading_rad: not finite");
  }
  if (obstacles != nullptr) {
    for (std::size_t i = 0; i < obstacles->size(); ++i) {
      std::string w;
      if (!(*obstacles)[i].IsValid(&w)) return Fail(why, "obstacles[" + std::to_string(i) + "]: " + w);
    }
  }
  for (std::size_t d = 0; d < others.size(); ++d) {
    if (others[d].size() != steps.size()) {
      return Fail(why, "others[" + std::to_string(d) + "]: need " + std::to_string(steps.size()) + " positions, got " +
                           std::to_string(others[d].size()));
    }
    for (const Vec3& q : others[d]) {
      if (!AllFinite(q)) return Fail(why, "others[" + std::to_string(d) + "]: a position is not finite");
    }
  }
  return true;
}

const char* ToString(MpcStatus s) {
  switch (s) {
    case MpcStatus::kConverged:
      return "converged";
    case MpcStatus::kBudgetCut:
      return "budget_cut";
    case MpcStatus::kFailed:
      return "failed";
    case MpcStatus::kInvalidInput:
      return "invalid_input";
  }
  return "?";
}

double MpcCost(const MpcParams& params, const MpcRequest& request, const std::vector<DroneInput>& inputs) {
  HorizonCost cost(params, request, /*knots=*/false);
  std::vector<double> u;
  for (const DroneInput& uk : inputs) u.insert(u.end(), uk.begin(), uk.end());
  std::vector<double> r(static_cast<std::size_t>(cost.residuals()));
  cost.EvaluateSteps(u.data(), r.data());
  double sum = 0.0;
  for (double v : r) sum += v * v;
  return 0.5 * sum;  // Ceres' convention: half the sum of squares
}

bool MpcLinearize(const MpcParams& params, const MpcRequest& request, const std::vector<double>& knots,
                  MpcJacobianMethod method, MpcLinearization* out) {
  std::string why;
  const int n = kDroneInputs * KnotCount(params.horizon, params.input_knot_steps);
  if (!params.IsValid(&why) || !request.IsValid(params.horizon, &why) || static_cast<int>(knots.size()) != n) {
    return false;
  }
  HorizonCost cost(params, request);
  out->rows = cost.residuals();
  out->cols = n;
  out->residuals.assign(static_cast<std::size_t>(out->rows), 0.0);
  out->jacobian.assign(static_cast<std::size_t>(out->rows) * static_cast<std::size_t>(n), 0.0);
  out->row_info = cost.rows();
  if (method == MpcJacobianMethod::kChained) {
    return HorizonChained(cost, n).Evaluate(knots.data(), out->residuals.data(), out->jacobian.data());
  }
  return HorizonAutodiff(cost, n).Evaluate(knots.data(), out->residuals.data(), out->jacobian.data());
}

void PredictTarget(const Vec3& position, double heading_rad, double speed_mps, double yaw_rate_rps, int n, double dt_s,
                   std::vector<Vec3>* positions, std::vector<double>* headings) {
  positions->clear();
  headings->clear();
  Vec3 p = position;
  double h = heading_rad;
  for (int k = 0; k < n; ++k) {
    // Midpoint heading over the step: exact enough for the car's turn rates at Δt = 0.1 s.
    const double hm = h + 0.5 * yaw_rate_rps * dt_s;
    p += dt_s * speed_mps * Vec3(std::cos(hm), std::sin(hm), 0.0);
    h += yaw_rate_rps * dt_s;
    positions->push_back(p);
    headings->push_back(h);
  }
}

std::vector<DroneInput> ViewpointMpc::InitialGuess(const MpcRequest& r) const {
  const auto n = static_cast<std::size_t>(params_.horizon);
  std::vector<DroneInput> u;
  if (params_.warm_start && previous_.size() == n) {
    // The previous solution shifted by one step, its last input repeated.
    u.assign(previous_.begin() + 1, previous_.end());
    u.push_back(previous_.back());
  } else {
    // Cold: hover, the gimbal aimed at the target from the current position and yaw.
    const Vec3 p(r.x0[0], r.x0[1], r.x0[2]);
    const Vec3 d = r.steps.front().target - p;
    const double bearing = std::atan2(d.y(), d.x());
    const double tilt = std::atan2(-d.z(), std::hypot(d.x(), d.y()));
    const DroneModelParams& m = params_.model;
    const double pan = std::clamp(WrapPi(bearing - r.x0[5]), -m.max_gimbal_pan_rad, m.max_gimbal_pan_rad);
    const double turn = WrapPi(bearing - r.x0[5] - pan);
    const double rate =
        std::clamp(turn / (params_.dt_s * static_cast<double>(n)), -m.max_yaw_rate_rps, m.max_yaw_rate_rps);
    u.assign(n, DroneInput{0.0, 0.0, rate, 0.0, std::clamp(tilt, m.min_gimbal_tilt_rad, m.max_gimbal_tilt_rad), pan});
  }
  const auto lo = params_.model.InputLower(), hi = params_.model.InputUpper();
  for (DroneInput& uk : u) {
    for (int i = 0; i < kDroneInputs; ++i) {
      const auto ii = static_cast<std::size_t>(i);
      uk[ii] = std::clamp(uk[ii], lo[ii], hi[ii]);
    }
  }
  return u;
}

MpcResult ViewpointMpc::Solve(const MpcRequest& request) {
  const core::Stopwatch t0;
  MpcResult out;
  const auto n = static_cast<std::size_t>(std::max(params_.horizon, 1));
  std::string why;
  if (!params_.IsValid(&why) || !request.IsValid(params_.horizon, &why)) {
    out.status = MpcStatus::kInvalidInput;
    out.message = why;
    out.inputs.assign(n, Hover(request.u_prev));
    Rollout(params_, request.x0, out.inputs, &out.states);
    return out;
  }
  const std::vector<DroneInput> guess = InitialGuess(request);  // per step
  const int ks = params_.input_knot_steps;
  const auto knots = static_cast<std::size_t>(KnotCount(params_.horizon, ks));
  std::vector<double> u;  // the unknowns: the knots, each the per-step guess at its step
  u.reserve(knots * kDroneInputs);
  for (std::size_t j = 0; j < knots; ++j) {
    const DroneInput& g = guess[std::min(n - 1, j * static_cast<std::size_t>(ks))];
    u.insert(u.end(), g.begin(), g.end());
  }

  auto* cost = new HorizonCostFunction(params_, request, static_cast<int>(u.size()));
  ceres::Problem problem;
  problem.AddResidualBlock(cost, nullptr, u.data());
  const auto lo = params_.model.InputLower(), hi = params_.model.InputUpper();
  for (std::size_t k = 0; k < knots; ++k) {
    for (std::size_t i = 0; i < static_cast<std::size_t>(kDroneInputs); ++i) {
      problem.SetParameterLowerBound(u.data(), static_cast<int>(k * kDroneInputs + i), lo[i]);
      problem.SetParameterUpperBound(u.data(), static_cast<int>(k * kDroneInputs + i), hi[i]);
    }
  }
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  so.dense_linear_algebra_library_type = ceres::LAPACK;
  so.max_num_iterations = params_.max_iterations;
  if (params_.max_wall_s > 0.0) so.max_solver_time_in_seconds = params_.max_wall_s;
  so.function_tolerance = 1e-6;
  so.gradient_tolerance = 1e-8;
  so.parameter_tolerance = 1e-8;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);

  out.iterations = static_cast<int>(summary.iterations.size()) - 1;  // iteration 0 is the start
  out.initial_cost = summary.initial_cost;
  out.message = summary.message;
  bool finite = std::all_of(u.begin(), u.end(), [](double v) { return std::isfinite(v); });
  if (summary.termination_type == ceres::CONVERGENCE && finite) {
    out.status = MpcStatus::kConverged;
  } else if (summary.termination_type == ceres::NO_CONVERGENCE && finite) {
    out.status = MpcStatus::kBudgetCut;
  } else {
    out.status = MpcStatus::kFailed;
  }
  if (out.status == MpcStatus::kFailed) {
    out.inputs = guess;
    out.cost = summary.initial_cost;
  } else {
    // Per-step inputs from the knots: convex combinations of knots within the bounds (Ceres
    // projects the knots onto them), so within the bounds too.
    out.inputs.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t j = k / static_cast<std::size_t>(ks), rem = k % static_cast<std::size_t>(ks);
      const double f = static_cast<double>(rem) / ks;
      for (std::size_t i = 0; i < static_cast<std::size_t>(kDroneInputs); ++i) {
        const double a = u[j * kDroneInputs + i];
        out.inputs[k][i] = rem == 0 ? a : (1.0 - f) * a + f * u[(j + 1) * kDroneInputs + i];
      }
    }
    out.cost = summary.final_cost;
  }
  Rollout(params_, request.x0, out.inputs, &out.states);
  previous_ = out.inputs;
  out.solve_time_s = t0.ElapsedSeconds();
  return out;
}

}  // namespace swarmtrack::videography
