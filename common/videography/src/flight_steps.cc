#include "swarmtrack/videography/flight_steps.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "swarmtrack/core/random.h"

namespace swarmtrack::videography {

namespace {

constexpr std::uint64_t kRoadmapTag = 0x7669647072ULL;  // "vidpr"

double ThreadCpuS() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Linear interpolation of a per-grid-step series at time t (clamped to the ends).
template <typename V>
V AtTime(const std::vector<V>& v, double dt, double t) {
  const double x = std::clamp(t / dt, 0.0, static_cast<double>(v.size() - 1));
  const auto k = std::min(static_cast<std::size_t>(x), v.size() - 1);
  if (k + 1 >= v.size()) return v.back();
  const double f = x - static_cast<double>(k);
  return v[k] * (1.0 - f) + v[k + 1] * f;
}

// The grid step AtTime uses at t (the lower of the two points it blends).
std::size_t GridIndex(double dt, std::size_t size, double t) {
  const double x = std::clamp(t / dt, 0.0, static_cast<double>(size - 1));
  return std::min(static_cast<std::size_t>(x), size - 1);
}

// AtTime over the full grid, evaluated on the window the schedule holds: the same arithmetic on
// the same points (so the distributed drone flies what the in-process one flies, bit for bit).
Vec3 ReferenceAt(const DroneSchedule& s, const ScheduledShot& l, double t) {
  const double x = std::clamp(t / s.grid_dt_s, 0.0, static_cast<double>(s.grid_size - 1));
  const auto k = std::min(static_cast<std::size_t>(x), s.grid_size - 1);
  const auto at = [&](std::size_t i) {
    return l.reference[std::min(i - std::min(i, l.first), l.reference.size() - 1)];
  };
  if (k + 1 >= s.grid_size) return at(s.grid_size - 1);
  const double f = x - static_cast<double>(k);
  return at(k) * (1.0 - f) + at(k + 1) * f;
}

std::string G(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

bool Fail(std::string* why, const std::string& text) {
  if (why != nullptr) *why = text;
  return false;
}

}  // namespace

void AchievedViewpoint(const Vec3& drone, const Vec3& target, double heading_rad, double* psi_deg,
                       double* theta_deg, double* rho_m) {
  const Vec3 d = drone - target;
  *rho_m = d.norm();
  *theta_deg = RadToDeg(std::atan2(d.z(), std::hypot(d.x(), d.y())));
  *psi_deg = RadToDeg(WrapPi(std::atan2(d.y(), d.x()) - heading_rad));
}

// ---- TargetTruth -----------------------------------------------------------------------------------
TargetTruth::TargetTruth(Trajectory lap) : lap_(std::move(lap)), heading_(lap_.Headings()) {
  for (std::size_t k = 0; k < lap_.size(); ++k) pos_.push_back(lap_.Position(k));
}
Vec3 TargetTruth::Position(double t) const { return AtTime(pos_, lap_.dt_s, t); }
double TargetTruth::Heading(double t) const {
  const double x = std::clamp(t / lap_.dt_s, 0.0, static_cast<double>(heading_.size() - 1));
  const auto k = std::min(static_cast<std::size_t>(x), heading_.size() - 1);
  if (k + 1 >= heading_.size()) return heading_.back();
  return heading_[k] + (x - static_cast<double>(k)) * WrapPi(heading_[k + 1] - heading_[k]);
}
double TargetTruth::Speed(double t) const {
  const double h = 0.5 * lap_.dt_s;
  return (Position(t + h) - Position(t - h)).norm() / (2 * h);
}
double TargetTruth::YawRate(double t) const {
  const double h = lap_.dt_s;
  return WrapPi(Heading(t + h) - Heading(t - h)) / (2 * h);
}
TargetState TargetTruth::At(double t) const { return {t, Position(t), Heading(t), Speed(t), YawRate(t)}; }

// ---- DroneSchedule ---------------------------------------------------------------------------------
bool DroneSchedule::IsValid(std::size_t scenario_shots, std::string* why) const {
  if (drone < 0) return Fail(why, "drone: must be >= 0 (got " + std::to_string(drone) + ")");
  if (!std::isfinite(grid_dt_s) || grid_dt_s <= 0.0) return Fail(why, "grid_dt_s: must be > 0");
  if (grid_size < 2) return Fail(why, "grid_size: must be >= 2 (got " + std::to_string(grid_size) + ")");
  const double lap_s = grid_dt_s * static_cast<double>(grid_size - 1);
  for (std::size_t i = 0; i < shots.size(); ++i) {
    const ScheduledShot& l = shots[i];
    const std::string f = "shots[" + std::to_string(i) + "]";
    if (l.shot >= scenario_shots) {
      return Fail(why, f + ".shot: " + std::to_string(l.shot) + " is not a shot of the scenario (it has " +
                           std::to_string(scenario_shots) + ")");
    }
    if (!std::isfinite(l.start_s) || !std::isfinite(l.end_s) || l.start_s < 0.0 || l.end_s <= l.start_s ||
        l.end_s > lap_s + 1e-9) {
      std::ostringstream s;
      s << f << ": the window [" << l.start_s << ", " << l.end_s << "] s is not inside the lap [0, " << lap_s << "]";
      return Fail(why, s.str());
    }
    if (i > 0 && l.start_s < shots[i - 1].end_s) return Fail(why, f + ": starts before the previous shot ends");
    if (!std::isfinite(l.shot_cost) || !std::isfinite(l.transition_cost)) return Fail(why, f + ": cost not finite");
    const std::size_t lo = GridIndex(grid_dt_s, grid_size, l.start_s);
    const std::size_t hi = std::min(GridIndex(grid_dt_s, grid_size, l.end_s) + 1, grid_size - 1);
    if (l.reference.empty() || l.first > lo || l.first + l.reference.size() <= hi) {
      return Fail(why, f + ".reference: grid points " + std::to_string(l.first) + ".." +
                           std::to_string(l.first + l.reference.size()) + " do not cover the shot's " +
                           std::to_string(lo) + ".." + std::to_string(hi));
    }
    for (const Vec3& p : l.reference) {
      if (!p.allFinite()) return Fail(why, f + ".reference: a point is not finite");
    }
    if (!l.approach.empty() && (i == 0 || l.approach.size() < 2))
      return Fail(why, f + ".approach: only a shot after another has one, of at least 2 points");
    for (const Vec3& p : l.approach) {
      if (!p.allFinite()) return Fail(why, f + ".approach: a point is not finite");
    }
  }
  return true;
}

DroneSchedule ScheduleOf(const Plan& plan, int drone) {
  DroneSchedule s;
  s.drone = drone;
  s.grid_dt_s = plan.mean.dt_s;
  for (const AssignedShot& a : plan.result.assignment) {
    if (a.drone != drone) continue;
    const std::vector<Vec3>& ref = plan.heuristics[a.shot].reference;
    s.grid_size = ref.size();
    ScheduledShot l;
    l.shot = a.shot;
    l.start_s = a.start_s;
    l.end_s = a.end_s;
    l.shot_cost = a.shot_cost;
    l.transition_cost = a.transition_cost;
    // One grid point of margin each side of what AtTime reads in the window.
    const std::size_t lo = GridIndex(s.grid_dt_s, ref.size(), a.start_s);
    const std::size_t hi = std::min(GridIndex(s.grid_dt_s, ref.size(), a.end_s) + 2, ref.size() - 1);
    l.first = lo == 0 ? 0 : lo - 1;
    l.reference.assign(ref.begin() + static_cast<std::ptrdiff_t>(l.first),
                       ref.begin() + static_cast<std::ptrdiff_t>(hi) + 1);
    s.shots.push_back(std::move(l));
  }
  std::sort(s.shots.begin(), s.shots.end(),
            [](const ScheduledShot& a, const ScheduledShot& b) { return a.start_s < b.start_s; });
  if (s.grid_size == 0) s.grid_size = plan.mean.size();
  return s;
}

ScheduleMode ModeAt(const DroneSchedule& s, double t) {
  ScheduleMode m;
  const auto& legs = s.shots;
  for (std::size_t i = 0; i < legs.size(); ++i) {
    const ScheduledShot& l = legs[i];
    m.leg = i;
    m.shot = l.shot;
    if (t >= l.start_s && t <= l.end_s) {
      m.in_shot = true;
      m.reference = ReferenceAt(s, l, t);
      return m;
    }
    if (t < l.start_s) {
      const Vec3 b = ReferenceAt(s, l, l.start_s);
      if (i == 0) {
        m.reference = b;
      } else {
        const ScheduledShot& p = legs[i - 1];
        const double f = (t - p.end_s) / std::max(1e-9, l.start_s - p.end_s);
        if (l.approach.size() >= 2) {
          m.reference = PointAlong(l.approach, f);
        } else {
          const Vec3 a = ReferenceAt(s, p, p.end_s);
          m.reference = a + f * (b - a);
        }
      }
      return m;
    }
  }
  const ScheduledShot& last = legs.back();
  m.leg = legs.size() - 1;
  m.shot = last.shot;
  m.reference = ReferenceAt(s, last, last.end_s);
  return m;
}

Vec3 ShotReferenceAt(const DroneSchedule& s, const ScheduledShot& l, double t_s) { return ReferenceAt(s, l, t_s); }

RoadmapParams RoadmapParamsOf(const VideographyScenario& s) {
  RoadmapParams r;
  double rho = 0.0;
  for (const Shot& shot : s.shots) rho = std::max(rho, shot.rho_m);
  const LapModelParams& c = s.target;
  // The eight spans ±L along x and ±W along y around its centre (target_model.h); the lateral
  // jitter is covered by the extra metre.
  const double wx = c.half_length_m + rho + 1.0, wy = c.half_width_m + rho + 1.0;
  r.lower = Vec3(c.centre.x() - wx, c.centre.y() - wy, s.mpc.model.min_altitude_m);
  r.upper = Vec3(c.centre.x() + wx, c.centre.y() + wy, s.mpc.model.max_altitude_m);
  r.clearance_m = s.mpc.obstacle_margin_m;
  r.milestones = s.planner.roadmap_milestones;
  r.seed = static_cast<std::uint32_t>(DeriveSeed(s.seed, {kRoadmapTag}) % 2147483646ULL) + 1U;
  return r;
}

core::Status PlanTransitions(const Roadmap& map, DroneSchedule* schedule) {
  std::vector<std::vector<Vec3>> paths(schedule->shots.size());
  for (std::size_t i = 1; i < schedule->shots.size(); ++i) {
    const ScheduledShot &p = schedule->shots[i - 1], &l = schedule->shots[i];
    const Vec3 a = ReferenceAt(*schedule, p, p.end_s), b = ReferenceAt(*schedule, l, l.start_s);
    const std::string what = "drone " + std::to_string(schedule->drone + 1) + ", from shot " +
                             std::to_string(p.shot + 1) + " to shot " + std::to_string(l.shot + 1) + ": ";
    const auto a1 = map.Exit(a);
    if (!a1) return MakeError(ErrorCode::kNoPath, what + a1.error().message);
    const auto b1 = map.Exit(b);
    if (!b1) return MakeError(ErrorCode::kNoPath, what + b1.error().message);
    const auto mid = map.Path(*a1, *b1);
    if (!mid) return MakeError(ErrorCode::kNoPath, what + mid.error().message);
    std::vector<Vec3>& path = paths[i];
    if (*a1 != a) path.push_back(a);
    path.insert(path.end(), mid->begin(), mid->end());
    if (*b1 != b) path.push_back(b);
  }
  for (std::size_t i = 1; i < schedule->shots.size(); ++i) schedule->shots[i].approach = std::move(paths[i]);
  return core::Status::Ok();
}

std::vector<Vec3> ShiftedTo(const PeerPrediction& p, std::uint64_t now, std::size_t horizon) {
  std::vector<Vec3> q;
  if (p.positions.empty()) return q;
  const std::uint64_t age = now > p.step ? now - p.step : 1;
  for (std::size_t j = 0; j < horizon; ++j) {
    const std::uint64_t i = std::min<std::uint64_t>(j + age, p.positions.size() - 1);
    q.push_back(p.positions[static_cast<std::size_t>(i)]);
  }
  return q;
}

// ---- PeerPredictions ------------------------------------------------------------------------------
void PeerPredictions::Add(PeerPrediction p) {
  if (p.drone < 0 || p.drone == self_ || static_cast<std::size_t>(p.drone) >= heard_.size() || p.positions.empty())
    return;
  auto& v = heard_[static_cast<std::size_t>(p.drone)];
  const auto at =
      std::lower_bound(v.begin(), v.end(), p.step, [](const PeerPrediction& a, std::uint64_t s) { return a.step < s; });
  if (at != v.end() && at->step == p.step) {
    *at = std::move(p);
  } else {
    v.insert(at, std::move(p));
  }
  if (v.size() > 64) v.erase(v.begin());
}

bool PeerPredictions::Complete(std::uint64_t k) const {
  if (k == 0) return true;
  for (std::size_t d = 0; d < heard_.size(); ++d) {
    if (static_cast<int>(d) == self_) continue;
    const auto& v = heard_[d];
    if (std::none_of(v.begin(), v.end(), [k](const PeerPrediction& p) { return p.step + 1 == k; })) return false;
  }
  return true;
}

std::vector<PeerPrediction> PeerPredictions::For(std::uint64_t k, std::uint64_t* late) const {
  std::vector<PeerPrediction> out;
  for (std::size_t d = 0; d < heard_.size(); ++d) {
    if (static_cast<int>(d) == self_) continue;
    const auto& v = heard_[d];
    const auto at =
        std::lower_bound(v.begin(), v.end(), k, [](const PeerPrediction& a, std::uint64_t s) { return a.step < s; });
    if (at == v.begin()) {  // nothing before step k
      if (late != nullptr && k > 0) ++*late;
      continue;
    }
    const PeerPrediction& p = *(at - 1);
    if (late != nullptr && p.step + 1 != k) ++*late;
    out.push_back(p);
  }
  return out;
}

// ---- DroneControl ----------------------------------------------------------------------------------
DroneControl::DroneControl(const VideographyScenario& s, const MpcParams& mpc, DroneSchedule schedule,
                           const Vec3& target0)
    : s_(s), mp_(mpc), schedule_(std::move(schedule)), mpc_(mpc) {
  Vec3 p0 = Vec3(0, 0, 0.5 * (mp_.model.min_altitude_m + mp_.model.max_altitude_m));
  if (!schedule_.shots.empty()) p0 = ReferenceAt(schedule_, schedule_.shots.front(), schedule_.shots.front().start_s);
  p0.z() = std::clamp(p0.z(), mp_.model.min_altitude_m, mp_.model.max_altitude_m);
  hover_ = p0;
  const Vec3 to = target0 - p0;
  x_ = {p0.x(), p0.y(), p0.z(), 0.0, 0.0, std::atan2(to.y(), to.x())};
}

TargetPrediction TargetSensing::Step(std::uint64_t k, const TargetState& measured) const {
  TargetPrediction p;
  p.step = k;
  p.measured = measured;
  PredictTarget(measured.position, measured.heading_rad, measured.speed_mps, measured.yaw_rate_rad_s, horizon_, dt_s_,
                &p.positions, &p.headings);
  return p;
}

DroneStepOutput DroneControl::Step(std::uint64_t k, const TargetState& target,
                                   const std::vector<PeerPrediction>& peers) {
  return Step(k, TargetSensing(mp_).Step(k, target), peers);
}

DroneStepOutput DroneControl::Step(std::uint64_t k, const TargetPrediction& target,
                                   const std::vector<PeerPrediction>& peers) {
  const auto n = static_cast<std::size_t>(mp_.horizon);
  const double t = static_cast<double>(k) * mp_.dt_s;
  if (target.positions.size() != n || target.headings.size() != n) {
    throw std::invalid_argument(
        "DroneControl::Step: the target prediction has " + std::to_string(target.positions.size()) + " positions and " +
        std::to_string(target.headings.size()) + " headings, the MPC's horizon is " + std::to_string(n));
  }
  const std::vector<Vec3>& tpos = target.positions;
  const std::vector<double>& thead = target.headings;
  MpcRequest r;
  r.x0 = x_;
  r.u_prev = u_;
  r.obstacles = &s_.obstacles;
  for (std::size_t j = 0; j < n; ++j) {
    ScheduleMode m;  // a drone without shots hovers where it started, camera as for shot 1
    m.reference = hover_;
    if (!schedule_.shots.empty()) m = ModeAt(schedule_, t + static_cast<double>(j + 1) * mp_.dt_s);
    MpcStepReference sr;
    sr.in_shot = m.in_shot;
    sr.shot = s_.shots[m.shot];
    sr.reference = m.reference;
    sr.target = tpos[j];
    sr.target_heading_rad = thead[j];
    r.steps.push_back(sr);
  }
  for (const PeerPrediction& p : peers) {
    if (p.drone == schedule_.drone || p.positions.empty()) continue;
    r.others.push_back(ShiftedTo(p, k, n));
  }
  DroneStepOutput o;
  o.step = k;
  o.state = x_;
  const double c0 = ThreadCpuS();
  const MpcResult res = mpc_.Solve(r);
  o.solve_cpu_ms = 1e3 * (ThreadCpuS() - c0);
  o.solve_ms = 1e3 * res.solve_time_s;
  o.status = res.status;
  o.iterations = res.iterations;
  u_ = res.inputs.front();
  o.input = u_;
  for (std::size_t j = 1; j < res.states.size(); ++j)
    o.prediction.emplace_back(res.states[j][0], res.states[j][1], res.states[j][2]);
  DroneState nx{};
  DroneStep(mp_.model, x_.data(), u_.data(), mp_.dt_s, nx.data());
  x_ = nx;
  return o;
}

DroneStepOutput DroneControl::Final(std::uint64_t k) const {
  DroneStepOutput o;
  o.step = k;
  o.state = x_;
  o.input = u_;
  return o;
}

// ---- FlightMetrics ---------------------------------------------------------------------------------
FlightMetrics::FlightMetrics(const VideographyScenario& s, std::vector<DroneSchedule> schedules, bool keep_trace)
    : s_(s),
      schedules_(std::move(schedules)),
      keep_trace_(keep_trace),
      min_sep_(std::numeric_limits<double>::infinity()),
      min_clear_(std::numeric_limits<double>::infinity()) {
  for (const DroneSchedule& d : schedules_) acc_.emplace_back(d.shots.size());
  if (keep_trace_) trace_.resize(schedules_.size());
}

void FlightMetrics::Observe(double t, const Vec3& tp, double th, const std::vector<DroneState>& x) {
  const std::size_t drones = schedules_.size();
  for (std::size_t d = 0; d < drones; ++d) {
    const Vec3 p(x[d][0], x[d][1], x[d][2]);
    for (const Ellipsoid& o : s_.obstacles) min_clear_ = std::min(min_clear_, o.DistanceOutside(p));
    for (std::size_t e = d + 1; e < drones; ++e)
      min_sep_ = std::min(min_sep_, (p - Vec3(x[e][0], x[e][1], x[e][2])).norm());
    if (schedules_[d].shots.empty()) continue;
    const ScheduleMode m = ModeAt(schedules_[d], t);
    double psi = 0, theta = 0, rho = 0;
    AchievedViewpoint(p, tp, th, &psi, &theta, &rho);
    const Shot& shot = s_.shots[m.shot];
    if (m.in_shot) {
      Acc& a = acc_[d][m.leg];
      a.psi += std::abs(RadToDeg(WrapPi(DegToRad(psi) - shot.psi_rad)));
      a.theta += std::abs(theta - RadToDeg(shot.theta_rad));
      a.rho += std::abs(rho - shot.rho_m);
      bool occluded = false;
      for (const Ellipsoid& o : s_.obstacles) occluded = occluded || o.SegmentIntersects(p, tp);
      a.occluded += occluded ? 1 : 0;
      a.steps += 1;
    }
    if (keep_trace_) {
      FlightSample fs;
      fs.t_s = t;
      fs.position = p;
      fs.psi_deg = psi;
      fs.theta_deg = theta;
      fs.rho_m = rho;
      if (m.in_shot) {
        fs.shot = static_cast<int>(m.shot);
        fs.ref_psi_deg = RadToDeg(shot.psi_rad);
        fs.ref_theta_deg = RadToDeg(shot.theta_rad);
        fs.ref_rho_m = shot.rho_m;
      }
      trace_[d].push_back(fs);
    }
  }
}

void FlightMetrics::AddSolve(const DroneStepOutput& o) {
  solve_cpu_ms_.push_back(o.solve_cpu_ms);
  solve_ms_.push_back(o.solve_ms);
  solves_ += 1;
  cuts_ += o.status == MpcStatus::kBudgetCut ? 1 : 0;
  failures_ += (o.status == MpcStatus::kFailed || o.status == MpcStatus::kInvalidInput) ? 1 : 0;
}

void FlightMetrics::Finish(TrialResult* out) const {
  out->shots.clear();
  for (std::size_t d = 0; d < schedules_.size(); ++d) {
    for (std::size_t i = 0; i < schedules_[d].shots.size(); ++i) {
      const ScheduledShot& l = schedules_[d].shots[i];
      const Acc& a = acc_[d][i];
      ShotOutcome o;
      o.shot = l.shot;
      o.drone = static_cast<int>(d);
      o.start_s = l.start_s;
      o.end_s = l.end_s;
      const double k = std::max(1, a.steps);
      o.psi_error_deg = a.psi / k;
      o.theta_error_deg = a.theta / k;
      o.rho_error_m = a.rho / k;
      o.occluded_fraction = a.occluded / k;
      o.steps = a.steps;
      out->shots.push_back(o);
    }
  }
  out->min_separation_m = min_sep_;
  out->min_obstacle_clearance_m = min_clear_;
  out->solve_ms = solve_ms_;
  out->solve_cpu_ms = solve_cpu_ms_;
  out->budget_cuts = cuts_;
  out->failures = failures_;
  out->solves = solves_;
  out->trace = trace_;
}

std::string TraceCsv(const TrialResult& r) {
  std::ostringstream s;
  s << "t_s,drone,x,y,z,psi_deg,theta_deg,rho_m,shot\n";
  const std::size_t steps = r.trace.empty() ? 0 : r.trace.front().size();
  for (std::size_t k = 0; k < steps; ++k) {
    for (std::size_t d = 0; d < r.trace.size(); ++d) {
      if (k >= r.trace[d].size()) continue;
      const FlightSample& f = r.trace[d][k];
      s << G(f.t_s) << "," << d + 1 << "," << G(f.position.x()) << "," << G(f.position.y()) << "," << G(f.position.z())
        << "," << G(f.psi_deg) << "," << G(f.theta_deg) << "," << G(f.rho_m) << "," << f.shot + 1 << "\n";
    }
  }
  return s.str();
}

std::string TrialSummaryText(const TrialResult& r) {
  std::ostringstream s;
  s << "swarmtrack-videography-trial 1\n"
    << "min_separation_m " << G(r.min_separation_m) << "\n"
    << "min_obstacle_clearance_m " << G(r.min_obstacle_clearance_m) << "\n"
    << "counts " << r.budget_cuts << " " << r.failures << " " << r.solves << "\n"
    << "wall_s " << G(r.wall_s) << "\n";
  for (const ShotOutcome& o : r.shots) {
    s << "shot " << o.shot << " " << o.drone << " " << G(o.start_s) << " " << G(o.end_s) << " " << G(o.psi_error_deg)
      << " " << G(o.theta_error_deg) << " " << G(o.rho_error_m) << " " << G(o.occluded_fraction) << " " << o.steps
      << "\n";
  }
  const std::size_t cpu = r.solve_cpu_ms.size();
  for (std::size_t i = 0; i < r.solve_ms.size(); ++i)
    s << "solve " << G(r.solve_ms[i]) << " " << G(i < cpu ? r.solve_cpu_ms[i] : kNaN) << "\n";
  s << "end\n";
  return s.str();
}

core::Result<TrialResult> ParseTrialSummary(const std::string& text) {
  auto result = TrialResult();
  TrialResult* out = &result;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  bool ended = false;
  const auto bad = [&](const std::string& what) {
    return MakeError(ErrorCode::kMalformed, "trial summary line " + std::to_string(n) + " ('" + line + "'): " + what);
  };
  // %.17g writes inf and nan, which operator>> does not read: strtod does.
  const auto num = [](std::istringstream& f, double* v) {
    std::string w;
    if (!(f >> w)) return false;
    char* end = nullptr;
    *v = std::strtod(w.c_str(), &end);
    return end != nullptr && *end == '\0';
  };
  while (std::getline(in, line)) {
    ++n;
    std::istringstream f(line);
    std::string key;
    f >> key;
    if (n == 1) {
      int version = 0;
      if (key != "swarmtrack-videography-trial" || !(f >> version) || version != 1)
        return bad("expected 'swarmtrack-videography-trial 1'");
      continue;
    }
    bool ok = true;
    if (key == "min_separation_m") {
      ok = num(f, &out->min_separation_m);
    } else if (key == "min_obstacle_clearance_m") {
      ok = num(f, &out->min_obstacle_clearance_m);
    } else if (key == "counts") {
      ok = static_cast<bool>(f >> out->budget_cuts >> out->failures >> out->solves);
    } else if (key == "wall_s") {
      ok = num(f, &out->wall_s);
    } else if (key == "shot") {
      ShotOutcome o;
      ok = static_cast<bool>(f >> o.shot >> o.drone) && num(f, &o.start_s) && num(f, &o.end_s) &&
           num(f, &o.psi_error_deg) && num(f, &o.theta_error_deg) && num(f, &o.rho_error_m) &&
           num(f, &o.occluded_fraction) && static_cast<bool>(f >> o.steps);
      out->shots.push_back(o);
    } else if (key == "solve") {
      double ms = 0, cpu = 0;
      ok = num(f, &ms) && num(f, &cpu);
      out->solve_ms.push_back(ms);
      out->solve_cpu_ms.push_back(cpu);
    } else if (key == "end") {
      ended = true;
      break;
    } else {
      return bad("unknown key '" + key + "'");
    }
    if (!ok) return bad("expected numbers after '" + key + "'");
  }
  if (n == 0) return bad("empty");
  if (!ended) return bad("no 'end' line (truncated)");
  return result;
}

}  // namespace swarmtrack::videography
