#pragma once
/// The videography target's trajectory distribution (§V): a ground vehicle (the paper's RC car)
/// driving laps around the obstacles with a varying speed profile and stops; warm-up laps; a
/// multivariate Gaussian over the time-indexed path fitted to them; sampling from it.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "swarmtrack/core/random.h"
#include "swarmtrack/core/types.h"

namespace swarmtrack::videography {

/// A time-indexed planar path: position k at time k * dt_s (world x, y in m; z is `height_m`).
struct Trajectory {
  double dt_s = 0.5;
  double height_m = 0.0;
  std::vector<Vec2> xy;

  std::size_t size() const { return xy.size(); }
  Vec3 Position(std::size_t k) const { return {xy[k].x(), xy[k].y(), height_m}; }
  /// Heading ψ_t at step k, rad (central difference); where the target is (nearly) stopped, below
  /// `moving_mps`, the last heading while moving is held (the first one before it ever moved).
  std::vector<double> Headings(double moving_mps = 0.05) const;
  /// Speed at step k, m/s (central difference).
  double Speed(std::size_t k) const;
};

/// A closed lemniscate (figure-eight) x = c_x + L sin u, y = c_y + W sin u cos u around two
/// obstacles (one in each lobe), driven with a speed that drops in the turns and with stops.
struct LapModelParams {
  Vec2 centre = Vec2::Zero();   ///< centre of the eight, m
  double half_length_m = 6.0;   ///< L, m, in (0, 1e3]
  double half_width_m = 4.0;    ///< W, m (lobe half-height is W/2), in (0, 1e3]
  double height_m = 0.1;        ///< height of the target's tracked point, m
  double lap_s = 90.0;          ///< nominal lap time (stops included), s
  double dt_s = 0.5;            ///< time step of the time-indexed path, s
  double turn_slowdown = 1.0;   ///< speed ∝ 1 / (1 + turn_slowdown * curvature * L), >= 0
  std::vector<double> stop_at;  ///< arc-length fractions in [0, 1) where the car stops
  double stop_s = 3.0;          ///< nominal stop duration, s
  double stop_std_s = 1.0;      ///< per-lap stop duration jitter (std, clamped at 0), s
  double speed_std = 0.04;      ///< per-lap relative speed scale jitter (std)
  double lateral_std_m = 0.3;   ///< per-lap lateral offset amplitude (std of the first harmonic), m

  /// False with the offending field named.
  bool IsValid(std::string* why) const;
  /// Steps of one lap: floor(lap_s / dt_s) + 1.
  std::size_t Steps() const;
};

/// The nominal path point at arc-length fraction `sigma` in [0, 1) (no lateral offset), m.
Vec2 LapPoint(const LapModelParams& p, double sigma);

/// One lap, time-indexed on [0, lap_s]: lap `index` of the stream `seed` (deterministic; laps of
/// different indices are independent). `nominal` = no jitter at all (speed, stops, offsets).
Trajectory DriveLap(const LapModelParams& p, std::uint64_t seed, std::uint64_t index, bool nominal = false);

/// A Gaussian over vectors: mean and a factor D with covariance D D^T + reg^2 I.
class Gaussian {
 public:
  /// Fits the sample mean and covariance (divisor n - 1) of the columns of `samples`; `reg_std`
  /// (>= 0) keeps the density proper when there are fewer samples than dimensions.
  static Gaussian Fit(const Eigen::MatrixXd& samples, double reg_std);

  const Eigen::VectorXd& mean() const { return mean_; }
  Eigen::MatrixXd Covariance() const;
  /// One draw: mean + D z + reg * w, z and w standard normal.
  Eigen::VectorXd Sample(Rng& rng) const;

 private:
  Eigen::VectorXd mean_;
  Eigen::MatrixXd factor_;
  double reg_std_ = 0.0;
};

/// The distribution 𝕐 over the target's time-indexed path (x0, y0, x1, y1, ...).
class TrajectoryDistribution {
 public:
  /// Fits to warm-up laps (all of one length and dt). `reg_std_m`: see Gaussian::Fit.
  static TrajectoryDistribution Fit(const std::vector<Trajectory>& laps, double reg_std_m);
  Trajectory Mean() const;
  Trajectory Sample(Rng& rng) const;
  const Gaussian& gaussian() const { return gaussian_; }

 private:
  Trajectory FromVector(const Eigen::VectorXd& v) const;
  Gaussian gaussian_;
  double dt_s_ = 0.5;
  double height_m_ = 0.0;
};

}  // namespace swarmtrack::videography
