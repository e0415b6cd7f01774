#pragma once
/// The drone + gimbal model of the viewpoint MPC (§IV-A) and of the simulated plant (the same model).
///
/// The paper flies a Parrot Bebop 2 that accepts desired roll and pitch, yaw rate, vertical speed
/// and gimbal angles. Our model of it (a choice; the paper gives none):
/// - state x = (p (world, m), v_xy (world, m/s), ψ_b (body yaw, rad)): 6 numbers;
/// - input u = (φ roll, ϑ pitch (rad), r yaw rate (rad/s), w vertical speed (m/s), γ gimbal tilt
///   (rad, positive looking down), β gimbal pan relative to the body (rad)): 6 numbers;
/// - the attitude and vertical-speed loops of the autopilot are taken as instantaneous (their time
///   constants, ~0.1 s, are below the MPC step): the commanded tilt gives the horizontal
///   acceleration a_xy = g R(ψ_b) (tan ϑ, -tan φ) - k_d v_xy (linear drag k_d), ż = w, ψ̇_b = r;
/// - the Bebop's gimbal is electronic (a crop of a fisheye image), so its angles are set at once;
/// - discrete time, step Δt, inputs held over a step (zero-order hold), exact for the position
///   under constant acceleration: p+ = p + Δt v + Δt²/2 a, v+ = v + Δt a (a evaluated at the start).
/// The camera looks along d = (cos γ cos(ψ_b + β), cos γ sin(ψ_b + β), -sin γ); its frame (shot.h):
/// z_c = d, x_c = (sin(ψ_b + β), -cos(ψ_b + β), 0) (right), y_c = z_c × x_c (down in the image).

#include <array>
#include <cmath>
#include <string>

#include "swarmtrack/core/types.h"

namespace swarmtrack::videography {

inline constexpr int kDroneStates = 6;  ///< px, py, pz, vx, vy, yaw
inline constexpr int kDroneInputs = 6;  ///< roll, pitch, yaw rate, vz, tilt, pan

/// Parameters and input/state limits (defaults: a Bebop 2 indoors).
struct DroneModelParams {
  double gravity_mps2 = 9.81;
  double drag_per_s = 0.5;                       ///< k_d, 1/s, >= 0
  double max_tilt_rad = DegToRad(20.0);          ///< |φ|, |ϑ| <= this, rad, in (0, 60°]
  double max_yaw_rate_rps = DegToRad(100.0);     ///< |r| <= this, rad/s, > 0
  double max_vz_mps = 1.0;                       ///< |w| <= this, m/s, > 0
  double min_gimbal_tilt_rad = DegToRad(-20.0);  ///< γ >= this (looking up), rad
  double max_gimbal_tilt_rad = DegToRad(80.0);   ///< γ <= this (looking down), rad
  double max_gimbal_pan_rad = DegToRad(35.0);    ///< |β| <= this, rad, in [0, 90°]
  double max_speed_mps = 2.0;                    ///< state limit: horizontal speed, m/s (a soft limit in the MPC)
  double min_altitude_m = 0.5;                   ///< state limit: z >= this, m
  double max_altitude_m = 5.0;                   ///< state limit: z <= this, m

  /// False with the offending field named.
  bool IsValid(std::string* why) const;
  /// Lower and upper bounds of each input, in the order of DroneInput.
  std::array<double, kDroneInputs> InputLower() const;
  std::array<double, kDroneInputs> InputUpper() const;
};

/// One discrete step of the model, on doubles (the plant) or Ceres jets (the MPC). `x` and `u` are
/// arrays of kDroneStates / kDroneInputs; `next` receives the state after `dt_s`.
template <typename T, typename U>
void DroneStep(const DroneModelParams& m, const T* x, const U* u, double dt_s, T* next) {
  using std::cos;
  using std::sin;
  using std::tan;
  const T c = cos(x[5]), s = sin(x[5]);
  // Body-frame acceleration (forward, left) from pitch (nose down = positive, forward) and roll
  // (right wing down = positive, to the right).
  const U fwd = m.gravity_mps2 * tan(u[1]);
  const U left = -m.gravity_mps2 * tan(u[0]);
  const T ax = c * fwd - s * left - m.drag_per_s * x[3];
  const T ay = s * fwd + c * left - m.drag_per_s * x[4];
  next[0] = x[0] + dt_s * x[3] + 0.5 * dt_s * dt_s * ax;
  next[1] = x[1] + dt_s * x[4] + 0.5 * dt_s * dt_s * ay;
  next[2] = x[2] + dt_s * u[3];
  next[3] = x[3] + dt_s * ax;
  next[4] = x[4] + dt_s * ay;
  next[5] = x[5] + dt_s * u[2];
}

/// DroneStep on doubles (`next`, the same arithmetic, so the same bits) and its derivatives at
/// (x, u): a = ∂next/∂x and b = ∂next/∂u, each 6 x 6 row-major (a[6 i + j] = ∂next_i/∂x_j).
/// Written out by hand from DroneStep (the MPC chains its Jacobian from them, per step; tested
/// against automatic differentiation of DroneStep over a horizon).
inline void DroneStepJacobian(const DroneModelParams& m, const double* x, const double* u, double dt_s, double* next,
                              double* a, double* b) {
  const double c = std::cos(x[5]), s = std::sin(x[5]);
  const double t0 = std::tan(u[0]), t1 = std::tan(u[1]);
  const double g = m.gravity_mps2, kd = m.drag_per_s;
  const double fwd = m.gravity_mps2 * t1;
  const double left = -m.gravity_mps2 * t0;
  {
    const double ax = c * fwd - s * left - m.drag_per_s * x[3];
    const double ay = s * fwd + c * left - m.drag_per_s * x[4];
    next[0] = x[0] + dt_s * x[3] + 0.5 * dt_s * dt_s * ax;
    next[1] = x[1] + dt_s * x[4] + 0.5 * dt_s * dt_s * ay;
    next[2] = x[2] + dt_s * u[3];
    next[3] = x[3] + dt_s * ax;
    next[4] = x[4] + dt_s * ay;
    next[5] = x[5] + dt_s * u[2];
  }
  const double dfwd = g * (1.0 + t1 * t1), dleft = -g * (1.0 + t0 * t0);  // d/du1 of fwd, d/du0 of left
  // a_x = c fwd - s left - kd v_x, a_y = s fwd + c left - kd v_y.
  const double ax_yaw = -s * fwd - c * left, ay_yaw = c * fwd - s * left;
  const double ax_u0 = -s * dleft, ax_u1 = c * dfwd, ay_u0 = c * dleft, ay_u1 = s * dfwd;
  const double h = 0.5 * dt_s * dt_s;
  for (int i = 0; i < kDroneStates * kDroneStates; ++i) a[i] = 0.0;
  for (int i = 0; i < kDroneStates * kDroneInputs; ++i) b[i] = 0.0;
  for (int i = 0; i < kDroneStates; ++i) a[i * kDroneStates + i] = 1.0;
  a[0 * 6 + 3] = dt_s - h * kd;
  a[0 * 6 + 5] = h * ax_yaw;
  a[1 * 6 + 4] = dt_s - h * kd;
  a[1 * 6 + 5] = h * ay_yaw;
  a[3 * 6 + 3] = 1.0 - dt_s * kd;
  a[3 * 6 + 5] = dt_s * ax_yaw;
  a[4 * 6 + 4] = 1.0 - dt_s * kd;
  a[4 * 6 + 5] = dt_s * ay_yaw;
  b[0 * 6 + 0] = h * ax_u0;
  b[0 * 6 + 1] = h * ax_u1;
  b[1 * 6 + 0] = h * ay_u0;
  b[1 * 6 + 1] = h * ay_u1;
  b[2 * 6 + 3] = dt_s;
  b[3 * 6 + 0] = dt_s * ax_u0;
  b[3 * 6 + 1] = dt_s * ax_u1;
  b[4 * 6 + 0] = dt_s * ay_u0;
  b[4 * 6 + 1] = dt_s * ay_u1;
  b[5 * 6 + 2] = dt_s;
}

/// The vector camera -> `target` expressed in the camera frame, for a drone at (x, y, z, yaw) with
/// gimbal tilt γ and pan β (see the file comment). T: double or a Ceres jet.
template <typename T>
void CameraFrameVector(const T* position, const T& yaw, const T& tilt, const T& pan, const T* target, T* out) {
  using std::cos;
  using std::sin;
  const T az = yaw + pan;
  const T ca = cos(az), sa = sin(az), cg = cos(tilt), sg = sin(tilt);
  const T zc[3] = {cg * ca, cg * sa, -sg};
  const T xc[3] = {sa, -ca, T(0.0)};
  const T yc[3] = {zc[1] * xc[2] - zc[2] * xc[1], zc[2] * xc[0] - zc[0] * xc[2], zc[0] * xc[1] - zc[1] * xc[0]};
  const T r[3] = {target[0] - position[0], target[1] - position[1], target[2] - position[2]};
  out[0] = xc[0] * r[0] + xc[1] * r[1] + xc[2] * r[2];
  out[1] = yc[0] * r[0] + yc[1] * r[1] + yc[2] * r[2];
  out[2] = zc[0] * r[0] + zc[1] * r[1] + zc[2] * r[2];
}

}  // namespace swarmtrack::videography
