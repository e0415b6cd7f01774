#pragma once
/// Ground-target motion models of the bearing-only tracking paper (§6).
///
/// State is explicit (TargetState) and Advance() is a function of it, so the world process and the
/// in-process simulator step the same target identically for a seed.

#include <string>

#include "swarmtrack/core/random.h"
#include "swarmtrack/core/types.h"

namespace swarmtrack::target {

enum class MotionKind {
  kStatic,            ///< p(t) = p0
  kConstantVelocity,  ///< p(t) = p0 + v t (§6.1, u(t) = 0)
  kFigureEight,       ///< p(t) = p0 + d [sin(4 pi w t), sin(2 pi w t)] (§6.1, eq. 14-15, see below)
  kSinger,            ///< man-like manoeuvring target (§6.2, eq. 16-17, see below)
};

/// Parses "static", "constant-velocity", "figure-eight", "singer"; false if unknown.
bool ParseMotionKind(const std::string& name, MotionKind* kind);
std::string ToString(MotionKind kind);

struct MotionParams {
  MotionKind kind = MotionKind::kStatic;
  Vec2 initial_position = Vec2::Zero();  ///< p(0), W, m
  /// Constant velocity: speed |v| in m/s along heading_deg (0 = +x, CCW). The paper writes
  /// x(0) = [0, 0, v, v], i.e. a 45 degree heading; we read "v in [0, 8] m/s" as the speed.
  double speed_mps = 0.0;
  double heading_deg = 45.0;
  /// Figure-eight amplitude d (m) and frequency omega (Hz). Eq. (14) integrated from rest drifts
  /// (see shared/notes/spec-notes.md); we use the periodic closed form it describes, which is the
  /// same acceleration with v(0) = (4 pi d w, 2 pi d w).
  double eight_amplitude_m = 20.0;
  double eight_frequency_hz = 0.0285;
  /// Singer model: da/dt = -alpha a + w, w white with intensity sigma^2 (sigma in m/s^3).
  /// Eq. (16)-(17) taken literally give da/dt = +alpha a - w (unstable); Singer's model, which the
  /// paper cites, is the stable one used here. With x(0) = [0,0,1,1,1,1] the literal initial
  /// acceleration (1, 1) m/s^2 decays over 1/alpha = 100 s and would carry the "man-like" target to
  /// ~40 m/s, faster than the UAVs, so the speed is capped at singer_max_speed_mps.
  double singer_alpha = 0.01;
  double singer_sigma = 0.1;
  Vec2 singer_initial_velocity = Vec2(1.0, 1.0);
  Vec2 singer_initial_acceleration = Vec2(1.0, 1.0);
  double singer_max_speed_mps = 2.0;
  double singer_substep_s = 0.01;  ///< Euler-Maruyama integration step

  bool IsValid(std::string* why) const;
};

struct TargetState {
  double time_s = 0.0;
  Vec2 position = Vec2::Zero();      ///< W, m
  Vec2 velocity = Vec2::Zero();      ///< W, m/s
  Vec2 acceleration = Vec2::Zero();  ///< W, m/s^2
};

/// State at t = 0.
TargetState Initial(const MotionParams& params);

/// State after dt seconds. `rng` is used by the Singer model only (kTargetMotion stream).
TargetState Advance(const MotionParams& params, const TargetState& state, double dt_s, Rng& rng);

}  // namespace swarmtrack::target
