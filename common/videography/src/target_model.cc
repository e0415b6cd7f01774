#include "swarmtrack/videography/target_model.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace swarmtrack::videography {

namespace {
constexpr std::size_t kTable = 4000;                  // arc-length table resolution per lap
constexpr std::uint64_t kLapTag = 0x7669646c6170ULL;  // "vidlap"

bool Fail(std::string* why, const std::string& field, const std::string& reason) {
  if (why != nullptr) *why = field + ": " + reason;
  return false;
}

Vec2 Gerono(const LapModelParams& p, double u) {
  return p.centre + Vec2(p.half_length_m * std::sin(u), p.half_width_m * std::sin(u) * std::cos(u));
}

// Cumulative arc length at u_k = 2 pi k / kTable, k = 0..kTable.
std::vector<double> ArcTable(const LapModelParams& p) {
  std::vector<double> s(kTable + 1, 0.0);
  for (std::size_t k = 1; k <= kTable; ++k) {
    const double u0 = 2 * kPi * static_cast<double>(k - 1) / kTable, u1 = 2 * kPi * static_cast<double>(k) / kTable;
    s[k] = s[k - 1] + (Gerono(p, u1) - Gerono(p, u0)).norm();
  }
  return s;
}

// Parameter u at arc-length fraction sigma (linear interpolation in the table).
double UAt(const std::vector<double>& table, double sigma) {
  sigma -= std::floor(sigma);
  const double target = sigma * table.back();
  const auto it = std::upper_bound(table.begin(), table.end(), target);
  const std::size_t k = static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(it - table.begin(), 1, kTable));
  const double f = (target - table[k - 1]) / std::max(1e-12, table[k] - table[k - 1]);
  return 2 * kPi * (static_cast<double>(k - 1) + f) / kTable;
}

double Curvature(const LapModelParams& p, double u) {
  const double L = p.half_length_m, W = p.half_width_m;
  const double dx = L * std::cos(u), dy = W * std::cos(2 * u);
  const double ddx = -L * std::sin(u), ddy = -2 * W * std::sin(2 * u);
  return std::abs(dx * ddy - dy * ddx) / std::pow(dx * dx + dy * dy, 1.5);
}

Vec2 Normal(const LapModelParams& p, double u) {
  const Vec2 t(p.half_length_m * std::cos(u), p.half_width_m * std::cos(2 * u));
  return Vec2(-t.y(), t.x()).normalized();
}
}  // namespace

bool LapModelParams::IsValid(std::string* why) const {
  if (!centre.allFinite() || centre.cwiseAbs().maxCoeff() > 1e4)
    return Fail(why, "centre", "must be finite, |x| <= 1e4");
  if (!(half_length_m > 0 && half_length_m <= 1e3)) return Fail(why, "half_length_m", "must be in (0, 1000]");
  if (!(half_width_m > 0 && half_width_m <= 1e3)) return Fail(why, "half_width_m", "must be in (0, 1000]");
  if (!(std::abs(height_m) <= 100)) return Fail(why, "height_m", "must be in [-100, 100]");
  if (!(dt_s > 0 && dt_s <= 10)) return Fail(why, "dt_s", "must be in (0, 10]");
  if (!(lap_s >= 2 * dt_s && lap_s <= 1e5)) return Fail(why, "lap_s", "must be in [2 dt_s, 1e5]");
  if (!(turn_slowdown >= 0 && turn_slowdown <= 100)) return Fail(why, "turn_slowdown", "must be in [0, 100]");
  for (double f : stop_at) {
    if (!(f >= 0 && f < 1)) return Fail(why, "stop_at", "every fraction must be in [0, 1)");
  }
  if (!(stop_s >= 0 && stop_std_s >= 0 && speed_std >= 0 && speed_std < 0.5 && lateral_std_m >= 0))
    return Fail(why, "stop_s", "stop_s, stop_std_s, lateral_std_m must be >= 0 and speed_std in [0, 0.5)");
  if (!(static_cast<double>(stop_at.size()) * stop_s < 0.8 * lap_s))
    return Fail(why, "stop_s", "the stops must take less than 80 % of the lap");
  return true;
}

std::size_t LapModelParams::Steps() const { return static_cast<std::size_t>(std::floor(lap_s / dt_s + 1e-9)) + 1; }

Vec2 LapPoint(const LapModelParams& p, double sigma) { return Gerono(p, UAt(ArcTable(p), sigma)); }

Trajectory DriveLap(const LapModelParams& p, std::uint64_t seed, std::uint64_t index, bool nominal) {
  Rng rng(DeriveSeed(seed, {kLapTag, index}));
  const std::vector<double> table = ArcTable(p);
  // Relative speed profile over the arc: slower in the turns. Its time integral fixes the nominal
  // speed so that the nominal lap (with nominal stops) takes lap_s.
  auto relative_speed = [&](double sigma) {
    return 1.0 / (1.0 + p.turn_slowdown * Curvature(p, UAt(table, sigma)) * p.half_length_m);
  };
  double time_unit = 0.0;  // ∫ dσ / v_rel
  const int kQuad = 2000;
  for (int i = 0; i < kQuad; ++i) time_unit += 1.0 / (kQuad * relative_speed((i + 0.5) / kQuad));
  const double driving_s = p.lap_s - static_cast<double>(p.stop_at.size()) * p.stop_s;
  const double base = time_unit / driving_s;  // σ per second at v_rel = 1

  const double scale = nominal ? 1.0 : 1.0 + p.speed_std * rng.Normal();
  std::vector<double> stops(p.stop_at.size(), p.stop_s);
  for (double& s : stops) s = nominal ? p.stop_s : std::max(0.0, p.stop_s + p.stop_std_s * rng.Normal());
  double amp[3] = {0, 0, 0}, phase[3] = {0, 0, 0};
  for (int m = 0; m < 3; ++m) {
    amp[m] = nominal ? 0.0 : p.lateral_std_m / (m + 1) * rng.Normal();
    phase[m] = rng.Uniform(0, 2 * kPi);
  }
  std::vector<double> stop_order(p.stop_at);
  std::sort(stop_order.begin(), stop_order.end());

  Trajectory out;
  out.dt_s = p.dt_s;
  out.height_m = p.height_m;
  const std::size_t steps = p.Steps();
  out.xy.reserve(steps);
  double sigma = 0.0;      // arc-length fraction travelled (not wrapped)
  double stop_left = 0.0;  // remaining time of the current stop
  std::size_t next_stop = 0;
  const int kSub = 20;  // Euler sub-steps per dt
  for (std::size_t k = 0; k < steps; ++k) {
    const double u = UAt(table, sigma);
    double offset = 0.0;
    for (int m = 0; m < 3; ++m) offset += amp[m] * std::sin(2 * kPi * (m + 1) * sigma + phase[m]);
    out.xy.push_back(Gerono(p, u) + offset * Normal(p, u));
    for (int sub = 0; sub < kSub; ++sub) {
      double h = p.dt_s / kSub;
      if (stop_left > 0.0) {
        const double wait = std::min(h, stop_left);
        stop_left -= wait;
        h -= wait;
      }
      if (h <= 0.0) continue;
      const double next = sigma + h * base * scale * relative_speed(sigma);
      if (next_stop < stop_order.size() && next >= stop_order[next_stop] && sigma < stop_order[next_stop]) {
        sigma = stop_order[next_stop];
        stop_left = stops[next_stop];
        ++next_stop;
        continue;
      }
      sigma = next;
    }
  }
  return out;
}

std::vector<double> Trajectory::Headings(double moving_mps) const {
  std::vector<double> h(xy.size(), 0.0);
  bool have = false;
  double last = 0.0;
  std::size_t first_moving = xy.size();
  for (std::size_t k = 0; k < xy.size(); ++k) {
    if (Speed(k) >= moving_mps) {
      const std::size_t a = k == 0 ? 0 : k - 1, b = std::min(xy.size() - 1, k + 1);
      const Vec2 d = xy[b] - xy[a];
      last = std::atan2(d.y(), d.x());
      if (!have) first_moving = k;
      have = true;
    }
    h[k] = last;
  }
  if (have) {
    for (std::size_t k = 0; k < first_moving; ++k) h[k] = h[first_moving];
  }
  return h;
}

double Trajectory::Speed(std::size_t k) const {
  if (xy.size() < 2) return 0.0;
  const std::size_t a = k == 0 ? 0 : k - 1, b = std::min(xy.size() - 1, k + 1);
  return (xy[b] - xy[a]).norm() / (dt_s * static_cast<double>(b - a));
}

Gaussian Gaussian::Fit(const Eigen::MatrixXd& samples, double reg_std) {
  Gaussian g;
  const Eigen::Index n = samples.cols();
  g.mean_ = samples.rowwise().mean();
  g.factor_ = samples.colwise() - g.mean_;
  if (n > 1) g.factor_ /= std::sqrt(static_cast<double>(n - 1));
  g.reg_std_ = reg_std;
  return g;
}

Eigen::MatrixXd Gaussian::Covariance() const {
  Eigen::MatrixXd c = factor_ * factor_.transpose();
  c.diagonal().array() += reg_std_ * reg_std_;
  return c;
}

Eigen::VectorXd Gaussian::Sample(Rng& rng) const {
  Eigen::VectorXd z(factor_.cols());
  for (Eigen::Index i = 0; i < z.size(); ++i) z[i] = rng.Normal();
  Eigen::VectorXd v = mean_ + factor_ * z;
  for (Eigen::Index i = 0; i < v.size(); ++i) v[i] += reg_std_ * rng.Normal();
  return v;
}

TrajectoryDistribution TrajectoryDistribution::Fit(const std::vector<Trajectory>& laps, double reg_std_m) {
  TrajectoryDistribution d;
  const std::size_t steps = laps.empty() ? 0 : laps.front().size();
  Eigen::MatrixXd m(2 * static_cast<Eigen::Index>(steps), static_cast<Eigen::Index>(laps.size()));
  for (std::size_t j = 0; j < laps.size(); ++j) {
    for (std::size_t k = 0; k < steps; ++k) {
      m.block<2, 1>(2 * static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(j)) = laps[j].xy.at(k);
    }
  }
  d.gaussian_ = Gaussian::Fit(m, reg_std_m);
  if (!laps.empty()) {
    d.dt_s_ = laps.front().dt_s;
    d.height_m_ = laps.front().height_m;
  }
  return d;
}

Trajectory TrajectoryDistribution::FromVector(const Eigen::VectorXd& v) const {
  Trajectory t;
  t.dt_s = dt_s_;
  t.height_m = height_m_;
  t.xy.resize(static_cast<std::size_t>(v.size() / 2));
  for (std::size_t k = 0; k < t.xy.size(); ++k) t.xy[k] = v.segment<2>(2 * static_cast<Eigen::Index>(k));
  return t;
}

Trajectory TrajectoryDistribution::Mean() const { return FromVector(gaussian_.mean()); }
Trajectory TrajectoryDistribution::Sample(Rng& rng) const { return FromVector(gaussian_.Sample(rng)); }

}  // namespace swarmtrack::videography
