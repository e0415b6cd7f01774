#include "swarmtrack/chameleon/vehicle_model.h"

#include <toml++/toml.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <exception>
#include <map>
#include <sstream>

#include "swarmtrack/chameleon/assignment.h"
#include "swarmtrack/chameleon/geolocation.h"
#include "swarmtrack/core/check.h"
#include "swarmtrack/scenario/field_reader.h"

namespace swarmtrack::chameleon {
namespace {

double EllipsePerimeter(double a, double b) {
  const double h = std::pow(a - b, 2) / std::pow(a + b, 2);
  return kPi * (a + b) * (1 + 3 * h / (10 + std::sqrt(4 - 3 * h)));
}

double WrapPi(double a) {
  a = std::remainder(a, 2.0 * kPi);
  return a;
}

double Towards(double from, double to, double max_step, bool wrap) {
  const double d = wrap ? WrapPi(to - from) : to - from;
  const double step = std::clamp(d, -max_step, max_step);
  return wrap ? WrapPi(from + step) : from + step;
}

bool Fail(std::string* why, const std::string& text) {
  if (why != nullptr) *why = text;
  return false;
}

/// ^wR_c of a camera with inertial orientation ^{c'}R_c.
Mat3 WorldFromCamera(const Mat3& c_prime_r_c) { return WorldFromPrimed() * c_prime_r_c; }

Mat3 CentralOrientation(const SensingState& s) {
  CentralGimbalSolution sol;
  if (CentralGimbalJoints(s.pose.rotation_w_b, &sol) != ErrorCode::kOk) return Mat3::Identity();
  return RotZ(sol.camera_yaw);
}

/// First-order horizontal variance of a flat-earth geolocation: (slant / f_pix)^2 sigma^2, with
/// the slant range stretched by 1/cos(gamma) along the line of sight (conservative on both axes).
double GeolocationVariance(const CameraIntrinsics& cam, const Vec3& camera_w, const Vec3& target_w,
                           double pixel_sigma) {
  const Vec3 d = target_w - camera_w;
  const double slant = d.norm();
  const double cos_g = std::max(1e-3, std::abs(d.z()) / std::max(slant, 1e-9));
  const double f_pix = std::min(cam.FocalWidthPix(), cam.FocalHeightPix());
  const double s = slant / f_pix * pixel_sigma / cos_g;
  return std::max(s * s, 1e-12);
}

}  // namespace

Vec3 TargetTrajectory::At(double t_s) const {
  if (motion) {
    Rng unused(0);  // closed-form kinds only (checked by the loader): no randomness
    const Vec2 p = target::Advance(*motion, target::Initial(*motion), t_s, unused).position;
    return Vec3(p.x(), p.y(), 0.0);
  }
  if (line) {
    const double len = (to - from).norm();
    if (!(len > 0.0)) return Vec3(from.x(), from.y(), 0.0);
    double s = std::fmod(speed_m_s * t_s, 2 * len);
    if (s > len) s = 2 * len - s;
    const Vec2 p = from + (to - from) * (s / len);
    return Vec3(p.x(), p.y(), 0.0);
  }
  const double th = phase_rad + omega_rad_s * t_s;
  const Vec2 local(semi_axes.x() * std::cos(th), semi_axes.y() * std::sin(th));
  const double c = std::cos(rotation_rad), s = std::sin(rotation_rad);
  const Vec2 p = center + Vec2(c * local.x() - s * local.y(), s * local.x() + c * local.y());
  return Vec3(p.x(), p.y(), 0.0);
}

bool VehicleConfig::IsValid(std::string* why) const {
  std::string w;
  if (!(dt_s > 0.0 && dt_s < 60.0)) return Fail(why, "dt_s must be in (0, 60) s");
  if (!central.IsValid(&w)) return Fail(why, "central camera: " + w);
  if (!central_offset_b.allFinite()) return Fail(why, "central camera offset is not finite");
  if (tracking.empty()) return Fail(why, "no tracking camera (one per target is expected)");
  for (std::size_t i = 0; i < tracking.size(); ++i) {
    if (!tracking[i].intrinsics.IsValid(&w)) return Fail(why, "tracking camera " + std::to_string(i) + ": " + w);
    if (!tracking[i].offset_b.allFinite())
      return Fail(why, "tracking camera " + std::to_string(i) + ": offset is not finite");
  }
  if (!(pixel_sigma >= 0.0 && pixel_sigma < 1e3)) return Fail(why, "pixel_sigma must be in [0, 1000) pix");
  if (!(gimbal_rate_rad_s > 0.0 && gimbal_rate_rad_s < 100.0))
    return Fail(why, "gimbal_rate_deg_s must be in (0, 5730)");
  if (!(switch_penalty_rad >= 0.0 && switch_penalty_rad < 10.0))
    return Fail(why, "switch_penalty_deg must be >= 0");
  if (!(max_speed_m_s > 0.0 && max_speed_m_s < 200.0)) return Fail(why, "max_speed must be in (0, 200) m/s");
  if (!initial_position.allFinite()) return Fail(why, "initial_position is not finite");
  if (!(initial_position.z() > 0.0)) return Fail(why, "initial_position: altitude must be > 0");
  if (base.focal_m.size() != tracking.size())
    return Fail(why, "one focal length per target/camera expected");
  // The index parameters: check them on a dummy, valid target set.
  PositioningProblem p = base;
  p.targets.clear();
  for (std::size_t i = 0; i < p.focal_m.size(); ++i) p.targets.emplace_back(static_cast<double>(i), 0.0, 0.0);
  if (!p.IsValid(&w)) return Fail(why, w);
  return true;
}

std::vector<Vec3> ChameleonScenario::TruthAt(int step) const {
  std::vector<Vec3> out;
  out.reserve(targets.size());
  for (const auto& t : targets) out.push_back(t.At(step * vehicle.dt_s));
  return out;
}

core::Result<ChameleonScenario> LoadChameleonScenario(const std::string& path) {
  const auto fail = [](std::string message) { return MakeError(ErrorCode::kInvalidInput, std::move(message)); };
  toml::table tbl;
  try {
    tbl = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << path << ":" << e.source().begin.line << ":" << e.source().begin.column << ": " << e.description();
    return fail(s.str());
  }
  // Every field through the scenarios' one reader: typed, range-checked, located, and a key it was
  // not asked for (a typo) is an error, not a silent default. The bounds are the loader's; the
  // configuration's own checks (VehicleConfig::IsValid) run after it.
  scenario::FieldReader r(tbl, path, {});
  ChameleonScenario s;
  s.name = "chameleon";
  r.String("name", &s.name);
  r.Int("steps", &s.steps, 1, 1000000);
  VehicleConfig& v = s.vehicle;
  v.dt_s = 0.5;
  v.base.h_min = 10.0;
  v.base.h_max = 100.0;
  v.base.gamma_lim_rad = DegToRad(70.0);
  v.base.r_lim = kNaN;
  r.Real("dt_s", &v.dt_s, 1e-6, 60.0);
  r.Real("h_min", &v.base.h_min, 1e-3, 1e5);
  r.Real("h_max", &v.base.h_max, 1e-3, 1e5);
  r.Degrees("gamma_lim_deg", &v.base.gamma_lim_rad, 1e-3, 89.999);
  r.Real("r_lim", &v.base.r_lim, 1e-12, 1.0);
  const std::size_t n = r.Tables("targets", 16);
  if (n == 0 && !r.Has("targets")) r.Error("targets", "no [[targets]]");
  for (std::size_t i = 0; i < n; ++i) {
    const std::string t = "targets[" + std::to_string(i) + "].";
    TargetTrajectory tr;
    const std::optional<int> kind =
        r.Choice(t + "kind", {"ellipse", "line", "static", "constant-velocity", "figure-eight"});
    double focal_mm = 50.0;
    r.Real(t + "focal_mm", &focal_mm, 1e-3, 1e4);
    tr.focal_m = focal_mm * 1e-3;
    if (kind == 1) {
      tr.line = true;
      tr.speed_m_s = 1.0;
      if (!r.Has(t + "from")) r.Error(t + "from", "a line needs from = [x, y]");
      if (!r.Has(t + "to")) r.Error(t + "to", "a line needs to = [x, y]");
      r.Vector2(t + "from", &tr.from, 1e6);
      r.Vector2(t + "to", &tr.to, 1e6);
      r.Real(t + "speed", &tr.speed_m_s, 0.0, 100.0);
    } else if (kind == 0 || !r.Has(t + "kind")) {  // ellipse, the default kind
      tr.speed_m_s = 1.0;
      if (!r.Has(t + "center")) r.Error(t + "center", "an ellipse needs center = [x, y]");
      if (!r.Has(t + "semi_axes")) r.Error(t + "semi_axes", "an ellipse needs semi_axes = [a, b]");
      r.Vector2(t + "center", &tr.center, 1e6);
      tr.semi_axes = Vec2::Zero();
      r.Vector2(t + "semi_axes", &tr.semi_axes, 1e6);
      if (r.Has(t + "semi_axes") && !(tr.semi_axes.minCoeff() > 0.0)) r.Error(t + "semi_axes", "both must be > 0");
      r.Degrees(t + "rotation_deg", &tr.rotation_rad, -360.0, 360.0);
      r.Degrees(t + "phase_deg", &tr.phase_rad, -360.0, 360.0);
      r.Real(t + "mean_speed", &tr.speed_m_s, 0.0, 100.0);
      if (tr.semi_axes.minCoeff() > 0.0)
        tr.omega_rad_s = 2 * kPi * tr.speed_m_s / EllipsePerimeter(tr.semi_axes.x(), tr.semi_axes.y());
    } else if (kind >= 2) {
      // The bearing-only world's motion models (common/target), same parameter names and bounds
      // as its [target] section (scenario.cc).
      target::MotionParams m;
      (void)target::ParseMotionKind(kind == 2 ? "static" : kind == 3 ? "constant-velocity" : "figure-eight", &m.kind);
      r.Vector2(t + "position", &m.initial_position, 1e6);
      r.Real(t + "speed", &m.speed_mps, 0.0, 100.0);
      r.Real(t + "heading_deg", &m.heading_deg, -360.0, 360.0);
      r.Real(t + "eight_amplitude_m", &m.eight_amplitude_m, 1e-3, 1e5);
      r.Real(t + "eight_frequency_hz", &m.eight_frequency_hz, 1e-6, 10.0);
      std::string w;
      if (!m.IsValid(&w)) r.Error(t + "kind", w);
      tr.motion = m;
      tr.speed_m_s = kind == 4 ? 2 * kPi * m.eight_frequency_hz * m.eight_amplitude_m * std::sqrt(5.0)  // peak
                               : m.speed_mps;
    }
    if (!(std::isfinite(tr.speed_m_s) && tr.speed_m_s >= 0.0 && tr.speed_m_s < 100.0))
      r.Error(t + "kind", "speed must be in [0, 100) m/s");
    s.targets.push_back(tr);
    v.base.focal_m.push_back(tr.focal_m);
  }
  // [chameleon]: the vehicle model (all optional).
  std::uint64_t seed = 1;
  r.U64("chameleon.seed", &seed);
  v.seed = seed;
  const std::optional<int> strategy =
      r.Choice("chameleon.strategy", {"naive-uniform", "naive-hull", "analytic", "opt-uniform", "opt-minmax"});
  v.strategy = Strategy::kOptUniform;
  if (strategy) {
    const char* names[] = {"naive-uniform", "naive-hull", "analytic", "opt-uniform", "opt-minmax"};
    (void)ParseStrategy(names[*strategy], &v.strategy);
  }
  double central_focal_mm = 2.0;
  r.Real("chameleon.central_focal_mm", &central_focal_mm, 1e-3, 1e4);
  v.central = CameraIntrinsics::WithFocal(central_focal_mm * 1e-3);
  v.pixel_sigma = 1.0;
  r.Real("chameleon.pixel_sigma", &v.pixel_sigma, 0.0, 999.0);
  v.gimbal_rate_rad_s = 1.5;
  r.Degrees("chameleon.gimbal_rate_deg_s", &v.gimbal_rate_rad_s, 1e-6, 5729.0);
  v.switch_penalty_rad = 0.1;
  r.Degrees("chameleon.switch_penalty_deg", &v.switch_penalty_rad, 0.0, 572.0);
  v.max_speed_m_s = 5.0;
  r.Real("chameleon.max_speed", &v.max_speed_m_s, 1e-6, 199.999);
  double arm = 0.15;
  r.Real("chameleon.camera_arm_m", &arm, 0.0, 100.0);
  v.initial_position = Vec3(0.0, 0.0, 0.5 * (v.base.h_min + v.base.h_max));
  r.Vector3("chameleon.initial_position", &v.initial_position, 1e6);
  r.ReportUnknownKeys();
  if (!r.errors().empty()) return fail(r.JoinedErrors());
  // Tracking cameras on a ring of radius `arm` below the body, camera i paired with target i.
  for (std::size_t i = 0; i < n; ++i) {
    const double a = 2 * kPi * static_cast<double>(i) / static_cast<double>(n);
    TrackingCameraConfig cam;
    cam.intrinsics = CameraIntrinsics::WithFocal(s.targets[i].focal_m);
    cam.offset_b = Vec3(arm * std::cos(a), arm * std::sin(a), -0.1);
    v.tracking.push_back(cam);
  }
  std::string w;
  if (!v.IsValid(&w)) return fail(path + ": " + w);
  return s;
}

SensingState InitialSensingState(const VehicleConfig& config, std::size_t target_count) {
  SensingState s;
  s.pose.position_w = config.initial_position;
  s.gimbals.resize(config.tracking.size());
  for (std::size_t i = 0; i < s.gimbals.size(); ++i) s.gimbals[i].target = i < target_count ? static_cast<int>(i) : -1;
  s.estimates.assign(target_count, TargetEstimate{});
  s.previous.assign(target_count, TargetEstimate{});
  s.pixel_noise = Rng::Stream(config.seed, StreamPurpose::kPixelNoise, {config.vehicle});
  return s;
}

std::optional<Eigen::Vector2d> ObservePixel(const CameraIntrinsics& cam, const Vec3& camera_w,
                                            const Mat3& c_prime_r_c, const Vec3& point_w) {
  const Vec3 p_c = WorldFromCamera(c_prime_r_c).transpose() * (point_w - camera_w);
  Eigen::Vector2d uv;
  if (Project(cam, p_c, &uv) != ErrorCode::kOk) return std::nullopt;
  if (!(uv.x() >= 0.0 && uv.x() < cam.n_pix_w && uv.y() >= 0.0 && uv.y() < cam.n_pix_h)) return std::nullopt;
  return uv;
}

Vec3 TrackingCameraPosition(const VehicleConfig& config, const SensingState& s, std::size_t i) {
  return s.pose.CameraPosition(config.tracking[i].offset_b);
}
Vec3 CentralCameraPosition(const VehicleConfig& config, const SensingState& s) {
  return s.pose.CameraPosition(config.central_offset_b);
}

std::vector<TargetEstimate> SensingStep(const VehicleConfig& config, const std::vector<Vec3>& truth,
                                        SensingState* state) {
  SensingState& s = *state;
  const std::size_t nt = truth.size();
  std::vector<TargetEstimate> est(nt);
  // Central camera: every target in its FOV. Draw noise for every target in a fixed order (two
  // draws per target and camera whatever the visibility) so the stream does not depend on it.
  const Vec3 c0 = CentralCameraPosition(config, s);
  const Mat3 r0 = CentralOrientation(s);
  CentralGimbalSolution csol;
  const double cam_yaw = CentralGimbalJoints(s.pose.rotation_w_b, &csol) == ErrorCode::kOk ? csol.camera_yaw : 0.0;
  for (std::size_t j = 0; j < nt; ++j) {
    const Eigen::Vector2d noise(s.pixel_noise.Normal(0.0, config.pixel_sigma), s.pixel_noise.Normal(0.0, config.pixel_sigma));
    const auto uv = ObservePixel(config.central, c0, r0, truth[j]);
    if (!uv) continue;
    const Eigen::Vector2d z = *uv + noise;
    Vec3 p;
    if (GeolocateCentral(config.central, z, c0, cam_yaw, &p) != ErrorCode::kOk || !p.allFinite()) continue;
    est[j].source = EstimateSource::kCentral;
    est[j].position = p;
    est[j].variance_m2 = GeolocationVariance(config.central, c0, p, config.pixel_sigma);
  }
  // Tracking cameras: only the allocated target, if in the FOV; overrides the central estimate.
  for (std::size_t i = 0; i < s.gimbals.size(); ++i) {
    const Eigen::Vector2d noise(s.pixel_noise.Normal(0.0, config.pixel_sigma), s.pixel_noise.Normal(0.0, config.pixel_sigma));
    const int j = s.gimbals[i].target;
    if (j < 0 || static_cast<std::size_t>(j) >= nt) continue;
    const auto ju = static_cast<std::size_t>(j);
    const Vec3 ci = TrackingCameraPosition(config, s, i);
    const Mat3 ri = CameraFromJoints(s.pose.rotation_w_b, s.gimbals[i].joints);
    const auto& cam = config.tracking[i].intrinsics;
    const auto uv = ObservePixel(cam, ci, ri, truth[ju]);
    if (!uv) continue;
    Vec3 p;
    if (GeolocateTracking(cam, *uv + noise, ci, ri, &p) != ErrorCode::kOk || !p.allFinite()) continue;
    est[ju].source = EstimateSource::kTracking;
    est[ju].camera = static_cast<int>(i);
    est[ju].position = p;
    est[ju].variance_m2 = GeolocationVariance(cam, ci, p, config.pixel_sigma);
  }
  s.previous = s.estimates;
  s.estimates = est;

  // Allocation for the next step over the targets with an estimate (Hungarian, assignment.h).
  std::vector<int> cols;
  std::vector<Vec3> targets;
  for (std::size_t j = 0; j < nt; ++j) {
    if (est[j].valid()) {
      cols.push_back(static_cast<int>(j));
      targets.push_back(est[j].position);
    }
  }
  if (!cols.empty()) {
    std::vector<Vec3> cams;
    for (std::size_t i = 0; i < s.gimbals.size(); ++i) cams.push_back(TrackingCameraPosition(config, s, i));
    Eigen::MatrixXd cost = VerticalityCost(cams, targets);
    for (Eigen::Index r = 0; r < cost.rows(); ++r) {
      for (Eigen::Index c = 0; c < cost.cols(); ++c) {
        if (s.gimbals[static_cast<std::size_t>(r)].target != cols[static_cast<std::size_t>(c)])
          cost(r, c) += config.switch_penalty_rad;
      }
    }
    const Assignment a = SolveAssignment(cost);
    if (a.status == ErrorCode::kOk) {
      // Targets that lost their estimate keep their camera (it keeps pointing at the last estimate).
      std::vector<bool> kept(s.gimbals.size(), false);
      for (std::size_t i = 0; i < s.gimbals.size(); ++i) {
        const int t = s.gimbals[i].target;
        if (t >= 0 && static_cast<std::size_t>(t) < nt && !est[static_cast<std::size_t>(t)].valid()) kept[i] = true;
      }
      for (std::size_t i = 0; i < s.gimbals.size(); ++i) {
        if (kept[i]) continue;
        const int c = a.row_to_col[i];
        s.gimbals[i].target = c >= 0 ? cols[static_cast<std::size_t>(c)] : -1;
      }
    }
  }
  return est;
}

void AdvanceVehicle(const VehicleConfig& config, const Vec3& setpoint, SensingState* state) {
  SensingState& s = *state;
  const double dt = config.dt_s;
  const Vec3 old = s.pose.position_w;
  if (setpoint.allFinite()) {
    const Vec3 d = setpoint - old;
    const double max_step = config.max_speed_m_s * dt;
    const double n = d.norm();
    s.pose.position_w = n <= max_step ? setpoint : Vec3(old + d * (max_step / n));
  }
  s.velocity = (s.pose.position_w - old) / dt;
  // Re-aim at each gimbal's target, predicted to t_{k+1} from the last two estimates.
  const double max_joint = config.gimbal_rate_rad_s * dt;
  for (std::size_t i = 0; i < s.gimbals.size(); ++i) {
    GimbalState& g = s.gimbals[i];
    if (g.target >= 0 && static_cast<std::size_t>(g.target) < s.estimates.size()) {
      const auto j = static_cast<std::size_t>(g.target);
      const TargetEstimate& e = s.estimates[j];
      if (e.valid()) {
        Vec3 aim = e.position;
        if (s.previous[j].valid()) aim += e.position - s.previous[j].position;  // constant velocity
        const Vec3 m = WorldFromPrimed().transpose() * (aim - TrackingCameraPosition(config, s, i));
        GimbalAngles ref;
        GimbalAngles joints;
        if (AimAtDirection(m, &ref, g.joints.yaw) == ErrorCode::kOk &&
            TrackingGimbalJoints(s.pose.rotation_w_b, GimbalRotation(ref), &joints) == ErrorCode::kOk) {
          g.command = joints;
        }
      }
    }
    g.joints.yaw = Towards(g.joints.yaw, g.command.yaw, max_joint, true);
    g.joints.roll = Towards(g.joints.roll, g.command.roll, max_joint, false);
    g.joints.pitch = Towards(g.joints.pitch, g.command.pitch, max_joint, false);
  }
  ++s.step;
}

std::vector<TargetReport> ToReports(VehicleId vehicle, std::uint64_t step, double dt_s,
                                    const std::vector<TargetEstimate>& estimates) {
  std::vector<TargetReport> out;
  for (std::size_t j = 0; j < estimates.size(); ++j) {
    if (!estimates[j].valid()) continue;
    TargetReport r;
    r.source = vehicle;
    r.target = static_cast<std::uint32_t>(j);
    r.step = step;
    r.stamp_ns = static_cast<std::int64_t>(std::llround(static_cast<double>(step) * dt_s * 1e9));
    r.position = estimates[j].position.head<2>();
    r.variance_m2 = estimates[j].variance_m2;
    r.position_covariance = estimates[j].variance_m2 * Mat2::Identity();
    out.push_back(r);
  }
  return out;
}

std::optional<TargetReport> PredictReport(const TargetReport& report, std::int64_t stamp_ns) {
  if (stamp_ns == report.stamp_ns) return report;
  if (!report.has_velocity) return std::nullopt;
  const double dt = static_cast<double>(stamp_ns - report.stamp_ns) * 1e-9;
  TargetReport r = report;
  r.stamp_ns = stamp_ns;
  r.position += dt * report.velocity;
  r.position_covariance += dt * (report.position_velocity_covariance + report.position_velocity_covariance.transpose()) +
                           dt * dt * report.velocity_covariance;
  r.position_covariance = 0.5 * (r.position_covariance + r.position_covariance.transpose());
  r.position_velocity_covariance += dt * report.velocity_covariance;
  r.variance_m2 = Eigen::SelfAdjointEigenSolver<Mat2>(r.position_covariance, Eigen::EigenvaluesOnly).eigenvalues()(1);
  return r;
}

void PeerReports::Add(const TargetReport& r) {
  auto& m = reports_[{r.source, r.target}];
  m[r.stamp_ns] = r;
  while (m.size() > depth_) m.erase(m.begin());
}

bool PeerReports::Reached(VehicleId source, std::uint32_t target, std::int64_t stamp_ns) const {
  const auto it = reports_.find({source, target});
  return it != reports_.end() && !it->second.empty() && it->second.rbegin()->first >= stamp_ns;
}

std::optional<TargetReport> PeerReports::At(VehicleId source, std::uint32_t target, std::int64_t stamp_ns) {
  const auto it = reports_.find({source, target});
  if (it == reports_.end()) return std::nullopt;
  auto& m = it->second;
  auto up = m.upper_bound(stamp_ns);  // first stamped > t
  if (up == m.begin()) return std::nullopt;
  const auto newest = std::prev(up);
  m.erase(m.begin(), newest);
  return PredictReport(newest->second, stamp_ns);
}

ControlOutput ControlStep(const VehicleConfig& config, std::size_t target_count,
                          const std::vector<TargetReport>& reports, ControlState* state) {
  ControlOutput out;
  // Group per target, sorted by source so that arrival order does not matter.
  std::map<std::uint32_t, std::vector<const TargetReport*>> per;
  for (const auto& r : reports) {
    if (r.target < target_count && r.position.allFinite() && r.position_covariance.allFinite()) {
      per[r.target].push_back(&r);
    }
  }
  PositioningProblem pb = config.base;
  pb.targets.clear();
  pb.focal_m.clear();
  std::vector<double> weights;
  for (auto& [j, list] : per) {
    std::stable_sort(list.begin(), list.end(),
                     [](const TargetReport* a, const TargetReport* b) { return a->source < b->source; });
    Vec2 p = list.front()->position;
    if (list.size() > 1) {
      // Information (inverse covariance) fusion: sources treated as independent (one chameleon's
      // geolocation noise is its own; of a bearing-only team, whose members share one consensus
      // estimate, list one member as a peer).
      Vec2 info_vec = Vec2::Zero();
      Mat2 info = Mat2::Zero();
      for (const auto* r : list) {
        const Mat2 y = r->position_covariance.inverse();
        info += y;
        info_vec += y * r->position;
      }
      p = info.ldlt().solve(info_vec);
    }
    pb.targets.emplace_back(p.x(), p.y(), 0.0);
    pb.focal_m.push_back(config.base.focal_m[j]);
    if (!config.base.weights.empty()) weights.push_back(config.base.weights[j]);
    out.targets_used.push_back(static_cast<int>(j));
  }
  pb.weights = weights;
  // Hold: the previous setpoint, or the start position before the first solution.
  out.setpoint = state->previous.allFinite() ? state->previous : config.initial_position;
  if (pb.targets.empty()) {
    out.result.status = ErrorCode::kInvalidInput;
    out.result.message = "no target estimate";
    return out;
  }
  SolveOptions o;
  if (state->previous.allFinite()) o.initial_guess = state->previous;
  out.result = SolvePositioning(pb, config.strategy, o);
  if ((out.result.status == ErrorCode::kOk || out.result.status == ErrorCode::kNotConverged) &&
      out.result.position.allFinite()) {
    out.setpoint = out.result.position;
    state->previous = out.setpoint;
  }
  return out;
}

SensingOutcome ScoreEstimates(const std::vector<Vec3>& truth, const std::vector<TargetEstimate>& estimates) {
  SWARMTRACK_CHECK(estimates.size() == truth.size(), "one estimate per true target");
  SensingOutcome out;
  for (std::size_t j = 0; j < estimates.size(); ++j) {
    if (!estimates[j].valid()) continue;
    ++out.geolocated;
    out.tracking += estimates[j].source == EstimateSource::kTracking ? 1 : 0;
    out.max_geolocation_error_m = std::max(out.max_geolocation_error_m, (estimates[j].position - truth[j]).norm());
  }
  return out;
}

SensingOutcome EvaluateSensing(const VehicleConfig& config, const std::vector<Vec3>& truth, const Vec3& position,
                               const std::vector<TargetEstimate>& estimates) {
  SWARMTRACK_CHECK(config.base.focal_m.size() >= truth.size(), "one focal length per true target in config.base");
  SensingOutcome out = ScoreEstimates(truth, estimates);
  PositioningProblem truth_problem = config.base;
  truth_problem.targets = truth;
  out.truth_metrics = Summarise(EvaluateTargets(truth_problem, position));
  return out;
}

std::vector<StepRecord> RunInProcess(const ChameleonScenario& scenario, int steps) {
  return RunInProcessTeam(scenario, {scenario.vehicle}, steps).front();
}

std::vector<std::vector<StepRecord>> RunInProcessTeam(const ChameleonScenario& scenario,
                                                      const std::vector<VehicleConfig>& vehicles, int steps) {
  const std::size_t n = vehicles.size();
  std::vector<SensingState> s;
  for (const auto& cfg : vehicles) s.push_back(InitialSensingState(cfg, scenario.targets.size()));
  std::vector<ControlState> c(n);
  std::vector<std::vector<StepRecord>> out(n);
  for (int k = 0; k < steps; ++k) {
    const std::vector<Vec3> truth = scenario.TruthAt(k);
    std::vector<StepRecord> rec(n);
    std::vector<TargetReport> all;
    for (std::size_t v = 0; v < n; ++v) {
      const VehicleConfig& cfg = vehicles[v];
      rec[v].step = static_cast<std::uint64_t>(k);
      rec[v].position = s[v].pose.position_w;
      const auto est = SensingStep(cfg, truth, &s[v]);
      const SensingOutcome outcome = EvaluateSensing(cfg, truth, rec[v].position, est);
      rec[v].geolocated = outcome.geolocated;
      rec[v].max_geolocation_error_m = outcome.max_geolocation_error_m;
      rec[v].truth_metrics = outcome.truth_metrics;
      for (auto& r : ToReports(cfg.vehicle, rec[v].step, cfg.dt_s, est)) all.push_back(r);
    }
    for (std::size_t v = 0; v < n; ++v) {
      const ControlOutput co = ControlStep(vehicles[v], truth.size(), all, &c[v]);
      rec[v].setpoint = co.setpoint;
      rec[v].index = co.result.index;
      AdvanceVehicle(vehicles[v], co.setpoint, &s[v]);
      out[v].push_back(rec[v]);
    }
  }
  return out;
}

}  // namespace swarmtrack::chameleon
