#include "swarmtrack/target/target_motion.h"

#include <cmath>

namespace swarmtrack::target {

bool ParseMotionKind(const std::string& name, MotionKind* kind) {
  if (name == "static") {
    *kind = MotionKind::kStatic;
  } else if (name == "constant-velocity") {
    *kind = MotionKind::kConstantVelocity;
  } else if (name == "figure-eight") {
    *kind = MotionKind::kFigureEight;
  } else if (name == "singer") {
    *kind = MotionKind::kSinger;
  } else {
    return false;
  }
  return true;
}

std::string ToString(MotionKind kind) {
  switch (kind) {
    case MotionKind::kStatic:
      return "static";
    case MotionKind::kConstantVelocity:
      return "constant-velocity";
    case MotionKind::kFigureEight:
      return "figure-eight";
    case MotionKind::kSinger:
      return "singer";
  }
  return "unknown";
}

bool MotionParams::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!initial_position.allFinite()) return fail("target.position must be finite");
  if (!std::isfinite(speed_mps) || speed_mps < 0.0 || speed_mps > 100.0) {
    return fail("target.speed must be in [0, 100] m/s");
  }
  if (!std::isfinite(heading_deg)) return fail("target.heading_deg must be finite");
  if (!(eight_amplitude_m > 0.0) || !std::isfinite(eight_amplitude_m)) {
    return fail("target.eight_amplitude_m must be > 0");
  }
  if (!(eight_frequency_hz > 0.0) || eight_frequency_hz > 10.0) {
    return fail("target.eight_frequency_hz must be in (0, 10]");
  }
  if (!(singer_alpha > 0.0) || !std::isfinite(singer_alpha)) return fail("target.singer_alpha must be > 0");
  if (!(singer_sigma >= 0.0) || !std::isfinite(singer_sigma)) return fail("target.singer_sigma must be >= 0");
  if (!singer_initial_velocity.allFinite() || !singer_initial_acceleration.allFinite()) {
    return fail("target.singer_velocity and target.singer_acceleration must be finite");
  }
  if (!(singer_max_speed_mps > 0.0)) return fail("target.singer_max_speed_mps must be > 0");
  if (!(singer_substep_s > 0.0) || singer_substep_s > 1.0) return fail("target.singer_substep_s must be in (0, 1]");
  return true;
}

namespace {

TargetState FigureEight(const MotionParams& p, double t) {
  const double w4 = 4.0 * kPi * p.eight_frequency_hz;
  const double w2 = 2.0 * kPi * p.eight_frequency_hz;
  const double d = p.eight_amplitude_m;
  TargetState s;
  s.time_s = t;
  s.position = p.initial_position + d * Vec2(std::sin(w4 * t), std::sin(w2 * t));
  s.velocity = d * Vec2(w4 * std::cos(w4 * t), w2 * std::cos(w2 * t));
  s.acceleration = -d * Vec2(w4 * w4 * std::sin(w4 * t), w2 * w2 * std::sin(w2 * t));
  return s;
}

Vec2 HeadingVelocity(const MotionParams& p) {
  const double h = DegToRad(p.heading_deg);
  return p.speed_mps * Vec2(std::cos(h), std::sin(h));
}

}  // namespace

TargetState Initial(const MotionParams& params) {
  TargetState s;
  s.position = params.initial_position;
  switch (params.kind) {
    case MotionKind::kStatic:
      break;
    case MotionKind::kConstantVelocity:
      s.velocity = HeadingVelocity(params);
      break;
    case MotionKind::kFigureEight:
      return FigureEight(params, 0.0);
    case MotionKind::kSinger:
      s.velocity = params.singer_initial_velocity;
      s.acceleration = params.singer_initial_acceleration;
      break;
  }
  return s;
}

TargetState Advance(const MotionParams& params, const TargetState& state, double dt_s, Rng& rng) {
  TargetState next = state;
  next.time_s = state.time_s + dt_s;
  switch (params.kind) {
    case MotionKind::kStatic:
      return next;
    case MotionKind::kConstantVelocity:
      next.position = state.position + dt_s * state.velocity;
      return next;
    case MotionKind::kFigureEight:
      return FigureEight(params, next.time_s);
    case MotionKind::kSinger: {
      const int substeps = std::max(1, static_cast<int>(std::ceil(dt_s / params.singer_substep_s - 1e-9)));
      const double h = dt_s / substeps;
      const double noise = params.singer_sigma * std::sqrt(h);
      for (int k = 0; k < substeps; ++k) {
        const Vec2 w(rng.Normal(), rng.Normal());
        next.position += h * next.velocity;
        next.velocity += h * next.acceleration;
        next.acceleration += -params.singer_alpha * h * next.acceleration + noise * w;
        const double speed = next.velocity.norm();
        if (speed > params.singer_max_speed_mps) {
          const Vec2 dir = next.velocity / speed;
          next.velocity = params.singer_max_speed_mps * dir;
          // A person at top speed can still turn or brake, not speed up further.
          const double outward = next.acceleration.dot(dir);
          if (outward > 0.0) next.acceleration -= outward * dir;
        }
      }
      return next;
    }
  }
  return next;
}

}  // namespace swarmtrack::target
