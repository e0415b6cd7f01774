#include "swarmtrack/videography/flight.h"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace swarmtrack::videography {

namespace {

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

// The car's ground truth (motion capture, as in §IV) at any time.
class TargetTruth {
 public:
  explicit TargetTruth(const Trajectory& t) : t_(t), heading_(t.Headings()) {
    for (std::size_t k = 0; k < t.size(); ++k) pos_.push_back(t.Position(k));
  }
  Vec3 Position(double time) const { return AtTime(pos_, t_.dt_s, time); }
  double Heading(double time) const {
    const double x = std::clamp(time / t_.dt_s, 0.0, static_cast<double>(heading_.size() - 1));
    const auto k = std::min(static_cast<std::size_t>(x), heading_.size() - 1);
    if (k + 1 >= heading_.size()) return heading_.back();
    return heading_[k] + (x - static_cast<double>(k)) * WrapPi(heading_[k + 1] - heading_[k]);
  }
  // Speed and yaw rate over the grid interval around `time` (the estimate a tracker would give).
  double Speed(double time) const {
    const double h = 0.5 * t_.dt_s;
    return (Position(time + h) - Position(time - h)).norm() / (2 * h);
  }
  double YawRate(double time) const {
    const double h = t_.dt_s;
    return WrapPi(Heading(time + h) - Heading(time - h)) / (2 * h);
  }

 private:
  const Trajectory& t_;
  std::vector<double> heading_;
  std::vector<Vec3> pos_;
};

// One drone's schedule: its shots in time order, with x̃ of each.
struct Leg {
  std::size_t shot;
  double start_s, end_s;
  const ShotHeuristic* h;
};

struct Mode {
  bool in_shot = false;
  std::size_t shot = 0;  // the shot filmed, or the next one (for C_x, C_y) between shots
  Vec3 reference = Vec3::Zero();
};

Mode ModeAt(const std::vector<Leg>& legs, double dt_grid, double t) {
  Mode m;
  for (std::size_t i = 0; i < legs.size(); ++i) {
    const Leg& l = legs[i];
    if (t >= l.start_s && t <= l.end_s) {
      m.in_shot = true;
      m.shot = l.shot;
      m.reference = AtTime(l.h->reference, dt_grid, t);
      return m;
    }
    if (t < l.start_s) {
      m.shot = l.shot;
      const Vec3 b = AtTime(l.h->reference, dt_grid, l.start_s);
      if (i == 0) {
        m.reference = b;
      } else {
        const Leg& p = legs[i - 1];
        const Vec3 a = AtTime(p.h->reference, dt_grid, p.end_s);
        const double f = (t - p.end_s) / std::max(1e-9, l.start_s - p.end_s);
        m.reference = a + f * (b - a);
      }
      return m;
    }
  }
  const Leg& last = legs.back();
  m.shot = last.shot;
  m.reference = AtTime(last.h->reference, dt_grid, last.end_s);
  return m;
}

void Viewpoint(const Vec3& drone, const Vec3& target, double heading, double* psi_deg, double* theta_deg,
               double* rho_m) {
  const Vec3 d = drone - target;
  *rho_m = d.norm();
  *theta_deg = RadToDeg(std::atan2(d.z(), std::hypot(d.x(), d.y())));
  *psi_deg = RadToDeg(WrapPi(std::atan2(d.y(), d.x()) - heading));
}

}  // namespace

bool FlightParams::IsValid(std::string* why) const {
  if (!std::isfinite(duration_s) || duration_s < 0.0) {
    if (why != nullptr) *why = "duration_s: must be >= 0 (got " + std::to_string(duration_s) + ")";
    return false;
  }
  return mpc.IsValid(why);
}

bool FlyTrial(const VideographyScenario& s, const Plan& plan, const FlightParams& params, int trial, bool keep_trace,
              TrialResult* out, std::string* why) {
  *out = TrialResult();
  if (!params.IsValid(why)) return false;
  if (plan.result.assignment.empty()) {
    if (why != nullptr) *why = "the plan has no assignment (status " + std::string(ToString(plan.result.status)) + ")";
    return false;
  }
  const auto wall0 = std::chrono::steady_clock::now();
  out->target = DriveLap(s.target, s.seed, params.trial_lap_offset + static_cast<std::uint64_t>(trial));
  const TargetTruth truth(out->target);
  const double grid = s.target.dt_s;
  const MpcParams& mp = params.mpc;
  const auto n = static_cast<std::size_t>(mp.horizon);
  const int drones = s.drones;

  std::vector<std::vector<Leg>> legs(static_cast<std::size_t>(drones));
  for (const AssignedShot& a : plan.result.assignment) {
    legs[static_cast<std::size_t>(a.drone)].push_back({a.shot, a.start_s, a.end_s, &plan.heuristics[a.shot]});
  }
  for (auto& l : legs) std::sort(l.begin(), l.end(), [](const Leg& a, const Leg& b) { return a.start_s < b.start_s; });

  // Start: hovering at x̃ of the drone's first shot at its start, facing the target.
  std::vector<DroneState> x(static_cast<std::size_t>(drones));
  std::vector<DroneInput> u(static_cast<std::size_t>(drones), DroneInput{});
  std::vector<ViewpointMpc> mpc;
  std::vector<std::vector<Vec3>> published(static_cast<std::size_t>(drones));  // x_1..x_N of the last solve
  for (int d = 0; d < drones; ++d) {
    const auto di = static_cast<std::size_t>(d);
    mpc.emplace_back(mp);
    Vec3 p0 = Vec3(0, 0, 0.5 * (mp.model.min_altitude_m + mp.model.max_altitude_m));
    if (!legs[di].empty()) p0 = AtTime(legs[di].front().h->reference, grid, legs[di].front().start_s);
    p0.z() = std::clamp(p0.z(), mp.model.min_altitude_m, mp.model.max_altitude_m);
    const Vec3 to = truth.Position(0.0) - p0;
    x[di] = {p0.x(), p0.y(), p0.z(), 0.0, 0.0, std::atan2(to.y(), to.x())};
  }
  if (keep_trace) out->trace.resize(static_cast<std::size_t>(drones));

  // Per assigned shot: sums over its control steps.
  struct Acc {
    double psi = 0, theta = 0, rho = 0;
    int occluded = 0, steps = 0;
  };
  std::vector<Acc> acc(plan.result.assignment.size());
  const auto index_of = [&](int drone, std::size_t shot) {
    for (std::size_t i = 0; i < plan.result.assignment.size(); ++i) {
      if (plan.result.assignment[i].drone == drone && plan.result.assignment[i].shot == shot) return i;
    }
    return plan.result.assignment.size();
  };

  out->min_separation_m = std::numeric_limits<double>::infinity();
  out->min_obstacle_clearance_m = std::numeric_limits<double>::infinity();
  const double duration = params.duration_s > 0.0 ? std::min(params.duration_s, s.target.lap_s) : s.target.lap_s;
  const auto steps = static_cast<int>(std::floor(duration / mp.dt_s + 1e-9));
  std::vector<std::vector<Vec3>> next_published(static_cast<std::size_t>(drones));
  for (int step = 0; step <= steps; ++step) {
    const double t = step * mp.dt_s;
    const Vec3 tp = truth.Position(t);
    const double th = truth.Heading(t);
    // Metrics at time t (before the step's control).
    for (int d = 0; d < drones; ++d) {
      const auto di = static_cast<std::size_t>(d);
      const Vec3 p(x[di][0], x[di][1], x[di][2]);
      for (const Ellipsoid& o : s.obstacles)
        out->min_obstacle_clearance_m = std::min(out->min_obstacle_clearance_m, o.DistanceOutside(p));
      for (int e = d + 1; e < drones; ++e) {
        const auto ei = static_cast<std::size_t>(e);
        out->min_separation_m = std::min(out->min_separation_m, (p - Vec3(x[ei][0], x[ei][1], x[ei][2])).norm());
      }
      const Mode m = ModeAt(legs[di], grid, t);
      double psi = 0, theta = 0, rho = 0;
      Viewpoint(p, tp, th, &psi, &theta, &rho);
      const Shot& shot = s.shots[m.shot];
      if (m.in_shot) {
        Acc& a = acc[index_of(d, m.shot)];
        a.psi += std::abs(RadToDeg(WrapPi(DegToRad(psi) - shot.psi_rad)));
        a.theta += std::abs(theta - RadToDeg(shot.theta_rad));
        a.rho += std::abs(rho - shot.rho_m);
        bool occluded = false;
        for (const Ellipsoid& o : s.obstacles) occluded = occluded || o.SegmentIntersects(p, tp);
        a.occluded += occluded ? 1 : 0;
        a.steps += 1;
      }
      if (keep_trace) {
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
        out->trace[di].push_back(fs);
      }
    }
    if (step == steps) break;
    // Control: every drone solves with the others' predictions from the previous step.
    std::vector<Vec3> tpos;
    std::vector<double> thead;
    PredictTarget(tp, th, truth.Speed(t), truth.YawRate(t), mp.horizon, mp.dt_s, &tpos, &thead);
    for (int d = 0; d < drones; ++d) {
      const auto di = static_cast<std::size_t>(d);
      MpcRequest r;
      r.x0 = x[di];
      r.u_prev = u[di];
      r.obstacles = &s.obstacles;
      for (std::size_t k = 0; k < n; ++k) {
        const Mode m = ModeAt(legs[di], grid, t + static_cast<double>(k + 1) * mp.dt_s);
        MpcStepReference sr;
        sr.in_shot = m.in_shot;
        sr.shot = s.shots[m.shot];
        sr.reference = m.reference;
        sr.target = tpos[k];
        sr.target_heading_rad = thead[k];
        r.steps.push_back(sr);
      }
      for (int e = 0; e < drones; ++e) {
        const auto ei = static_cast<std::size_t>(e);
        if (e == d || published[ei].empty()) continue;
        std::vector<Vec3> q(published[ei].begin() + 1, published[ei].end());  // one step older
        q.push_back(published[ei].back());
        r.others.push_back(std::move(q));
      }
      const double c0 = ThreadCpuS();
      const MpcResult res = mpc[di].Solve(r);
      out->solve_cpu_ms.push_back(1e3 * (ThreadCpuS() - c0));
      out->solve_ms.push_back(1e3 * res.solve_time_s);
      out->solves += 1;
      out->budget_cuts += res.status == MpcStatus::kBudgetCut ? 1 : 0;
      out->failures += (res.status == MpcStatus::kFailed || res.status == MpcStatus::kInvalidInput) ? 1 : 0;
      u[di] = res.inputs.front();
      next_published[di].clear();
      for (std::size_t k = 1; k < res.states.size(); ++k) {
        next_published[di].emplace_back(res.states[k][0], res.states[k][1], res.states[k][2]);
      }
    }
    for (int d = 0; d < drones; ++d) {
      const auto di = static_cast<std::size_t>(d);
      DroneState nx{};
      DroneStep(mp.model, x[di].data(), u[di].data(), mp.dt_s, nx.data());
      x[di] = nx;
      published[di] = next_published[di];
    }
  }
  for (std::size_t i = 0; i < plan.result.assignment.size(); ++i) {
    const AssignedShot& a = plan.result.assignment[i];
    ShotOutcome o;
    o.shot = a.shot;
    o.drone = a.drone;
    o.start_s = a.start_s;
    o.end_s = a.end_s;
    const double k = std::max(1, acc[i].steps);
    o.psi_error_deg = acc[i].psi / k;
    o.theta_error_deg = acc[i].theta / k;
    o.rho_error_m = acc[i].rho / k;
    o.occluded_fraction = acc[i].occluded / k;
    o.steps = acc[i].steps;
    out->shots.push_back(o);
  }
  out->wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return true;
}

}  // namespace swarmtrack::videography
