// Simulated chameleon vehicle (vehicle_model.h): noisy geolocation, rate-limited gimbals, FOV,
// and a full in-process run of §5 Experiment 1.

#include "swarmtrack/chameleon/vehicle_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>

#include "swarmtrack/chameleon/geolocation.h"
#include "swarmtrack/test_support/support.h"

namespace swarmtrack::chameleon {
namespace {

/// LoadChameleonScenario into *sc; false with the error's message in *why.
bool Load(const std::string& path, ChameleonScenario* sc, std::string* why) {
  auto r = LoadChameleonScenario(path);
  if (!r) {
    *why = r.error().message;
    return false;
  }
  *sc = std::move(r).value();
  return true;
}

std::string ScenarioPath(const std::string& name) {
  const std::string src = test::SourceDir();
  return (src.empty() ? std::string(".") : src) + "/scenarios/chameleon/" + name;
}

VehicleConfig OneCameraConfig(double focal_m) {
  VehicleConfig c;
  TrackingCameraConfig t;
  t.intrinsics = CameraIntrinsics::WithFocal(focal_m);
  c.tracking.push_back(t);
  c.base.focal_m = {focal_m};
  c.initial_position = Vec3(0.0, 0.0, 60.0);
  return c;
}

TEST(ChameleonVehicle, ExperimentScenariosLoad) {
  for (const char* name : {"experiment1.toml", "experiment2.toml"}) {
    ChameleonScenario sc;
    std::string why;
    ASSERT_TRUE(Load(ScenarioPath(name), &sc, &why)) << name << ": " << why;
    EXPECT_EQ(sc.targets.size(), 4u);
    EXPECT_EQ(sc.vehicle.tracking.size(), 4u);
    EXPECT_EQ(sc.steps, 200);
  }
  ChameleonScenario sc;
  std::string why;
  EXPECT_FALSE(Load("/nonexistent.toml", &sc, &why));
  EXPECT_FALSE(why.empty());
}

// The chameleon scenarios go through the scenarios' one field reader (scenario/field_reader.h): a
// misspelt key or a value out of its range is an error naming the key and its place, not a silent
// default; every shipped scenario loads.
TEST(ChameleonVehicle, ScenarioTyposAndRangesAreErrorsNamingTheKey) {
  for (const char* name : {"experiment1.toml", "experiment2.toml", "shared-eight.toml"}) {
    ChameleonScenario sc;
    std::string why;
    EXPECT_TRUE(Load(ScenarioPath(name), &sc, &why)) << name << ": " << why;
  }
  const std::string dir = test::MakeTempDir("chameleon-toml");
  ASSERT_FALSE(dir.empty());
  const std::string head = "name = \"t\"\nsteps = 10\ndt_s = 0.5\n";
  const std::string target = "[[targets]]\nkind = \"ellipse\"\ncenter = [0.0, 0.0]\nsemi_axes = [10.0, 5.0]\n";
  auto load = [&](const std::string& file, const std::string& text, std::string* why) {
    const std::string path = dir + "/" + file;
    std::ofstream(path) << text;
    ChameleonScenario sc;
    return Load(path, &sc, why);
  };
  std::string why;
  ASSERT_TRUE(load("good.toml", head + target + "[chameleon]\nmax_speed = 6.0\n", &why)) << why;
  // A typo at the top, in a target and in [chameleon]: each named with its place.
  EXPECT_FALSE(load("top.toml", head + "h_mni = 5.0\n" + target, &why));
  EXPECT_NE(why.find("'h_mni'"), std::string::npos) << why;
  EXPECT_NE(why.find("unknown field"), std::string::npos) << why;
  EXPECT_NE(why.find("top.toml:4"), std::string::npos) << "line of the key: " << why;
  EXPECT_FALSE(load("target.toml", head + target + "mean_sped = 2.0\n", &why));
  EXPECT_NE(why.find("'targets[0].mean_sped'"), std::string::npos) << why;
  EXPECT_FALSE(load("section.toml", head + target + "[chameleon]\nmax_sped = 6.0\n", &why));
  EXPECT_NE(why.find("'chameleon.max_sped'"), std::string::npos) << why;
  // A key of another target kind is no setting of this one.
  EXPECT_FALSE(load("kind.toml", head + target + "speed = 2.0\n", &why));
  EXPECT_NE(why.find("'targets[0].speed'"), std::string::npos) << why;
  // Out of range, and of the wrong type.
  EXPECT_FALSE(load("range.toml", head + target + "[chameleon]\nmax_speed = 500.0\n", &why));
  EXPECT_NE(why.find("'chameleon.max_speed'"), std::string::npos) << why;
  EXPECT_NE(why.find("must be in"), std::string::npos) << why;
  EXPECT_FALSE(load("steps.toml", "name = \"t\"\nsteps = 0\n" + target, &why));
  EXPECT_NE(why.find("'steps'"), std::string::npos) << why;
  EXPECT_FALSE(load("type.toml", head + target + "focal_mm = \"fifty\"\n", &why));
  EXPECT_NE(why.find("'targets[0].focal_mm'"), std::string::npos) << why;
  EXPECT_NE(why.find("expected a number"), std::string::npos) << why;
  EXPECT_FALSE(load("strategy.toml", head + target + "[chameleon]\nstrategy = \"best\"\n", &why));
  EXPECT_NE(why.find("'chameleon.strategy'"), std::string::npos) << why;
  EXPECT_FALSE(load("none.toml", head, &why));
  EXPECT_NE(why.find("targets"), std::string::npos) << why;
}

TEST(ChameleonVehicle, InvalidConfigIsNamed) {
  VehicleConfig c = OneCameraConfig(0.05);
  std::string why;
  EXPECT_TRUE(c.IsValid(&why)) << why;
  c.gimbal_rate_rad_s = -1.0;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("gimbal_rate"), std::string::npos) << why;
  c = OneCameraConfig(0.05);
  c.base.h_max = 5.0;
  EXPECT_FALSE(c.IsValid(&why));
}

// Central-camera geolocation of a target straight below from 60 m, f = 2 mm, sigma = 1 pix:
// ground sample distance g = h rho / f; the error per axis must have std-dev ~ g sigma.
TEST(ChameleonVehicle, GeolocationErrorConsistentWithPixelNoise) {
  VehicleConfig c = OneCameraConfig(0.05);
  c.pixel_sigma = 1.0;
  SensingState s = InitialSensingState(c, 1);
  s.gimbals[0].target = -1;  // central camera only
  const Vec3 truth(3.0, -2.0, 0.0);
  const double h = CentralCameraPosition(c, s).z();
  const double gsd = h / c.central.FocalWidthPix();
  const int n = 4000;
  double sx = 0.0, sy = 0.0, sxx = 0.0, syy = 0.0, var_reported = 0.0;
  for (int k = 0; k < n; ++k) {
    const auto est = SensingStep(c, {truth}, &s);
    ASSERT_EQ(est[0].source, EstimateSource::kCentral);
    const Vec3 e = est[0].position - truth;
    sx += e.x();
    sy += e.y();
    sxx += e.x() * e.x();
    syy += e.y() * e.y();
    var_reported = est[0].variance_m2;
    s.gimbals[0].target = -1;
  }
  const double mx = sx / n, my = sy / n;
  const double stdx = std::sqrt(sxx / n - mx * mx), stdy = std::sqrt(syy / n - my * my);
  // Off-nadir by ~3.6 m at 60 m: the GSD changes by < 1 %; 4000 samples: std within ~3 %.
  EXPECT_NEAR(stdx / gsd, 1.0, 0.06) << "gsd " << gsd;
  EXPECT_NEAR(stdy * c.central.FocalHeightPix() / h, 1.0, 0.06);
  EXPECT_LT(std::abs(mx), 4 * gsd / std::sqrt(n));  // unbiased
  EXPECT_LT(std::abs(my), 4 * gsd / std::sqrt(n));
  EXPECT_GE(var_reported, 0.9 * gsd * gsd);  // reported variance is not optimistic
  // Zero noise: exact.
  c.pixel_sigma = 0.0;
  SensingState z = InitialSensingState(c, 1);
  z.gimbals[0].target = -1;
  const auto est = SensingStep(c, {truth}, &z);
  EXPECT_LT((est[0].position - truth).norm(), 1e-9);
}

TEST(ChameleonVehicle, GimbalConvergesWithinRateLimit) {
  VehicleConfig c = OneCameraConfig(0.05);
  c.pixel_sigma = 0.0;
  c.gimbal_rate_rad_s = 0.4;
  SensingState s = InitialSensingState(c, 1);
  const Vec3 truth(-40.0, 30.0, 0.0);  // 40 deg off nadir, outside the narrow FOV at start
  const double max_step = c.gimbal_rate_rad_s * c.dt_s;
  bool tracked = false;
  for (int k = 0; k < 20; ++k) {
    const auto est = SensingStep(c, {truth}, &s);
    ASSERT_TRUE(est[0].valid());
    if (est[0].source == EstimateSource::kTracking) tracked = true;
    const GimbalAngles before = s.gimbals[0].joints;
    AdvanceVehicle(c, s.pose.position_w, &s);
    const GimbalAngles& after = s.gimbals[0].joints;
    EXPECT_LE(std::abs(std::remainder(after.yaw - before.yaw, 2 * kPi)), max_step + 1e-12);
    EXPECT_LE(std::abs(after.roll - before.roll), max_step + 1e-12);
    EXPECT_LE(std::abs(after.pitch - before.pitch), max_step + 1e-12);
  }
  EXPECT_TRUE(tracked);
  // Converged: joints equal the command, and the command puts the target on the optical axis.
  const GimbalState& g = s.gimbals[0];
  EXPECT_NEAR(std::remainder(g.joints.yaw - g.command.yaw, 2 * kPi), 0.0, 1e-9);
  EXPECT_NEAR(g.joints.pitch, g.command.pitch, 1e-9);
  const auto uv = ObservePixel(c.tracking[0].intrinsics, TrackingCameraPosition(c, s, 0),
                               CameraFromJoints(s.pose.rotation_w_b, g.joints), truth);
  ASSERT_TRUE(uv.has_value());
  EXPECT_NEAR(uv->x(), c.tracking[0].intrinsics.u0_pix, 1e-6);
  EXPECT_NEAR(uv->y(), c.tracking[0].intrinsics.v0_pix, 1e-6);
  const auto est = SensingStep(c, {truth}, &s);
  EXPECT_EQ(est[0].source, EstimateSource::kTracking);
  EXPECT_LT((est[0].position - truth).norm(), 1e-6);
}

TEST(ChameleonVehicle, TargetOutsideEveryFovIsNotGeolocated) {
  VehicleConfig c = OneCameraConfig(0.05);
  SensingState s = InitialSensingState(c, 2);
  // At 60 m the f = 2 mm central camera sees +-92 m x +-68 m; (500, 0) is far outside, and the
  // tracking camera looks straight down with a +-3.5 deg FOV.
  const auto est = SensingStep(c, {Vec3(500.0, 0.0, 0.0), Vec3(0.0, 300.0, 0.0)}, &s);
  EXPECT_FALSE(est[0].valid());
  EXPECT_FALSE(est[1].valid());
  EXPECT_TRUE(ToReports(0, 0, 0.5, est).empty());
  // Control with no report holds the previous setpoint (the start position at first), says why.
  ControlState cs;
  const auto co = ControlStep(c, 2, {}, &cs);
  EXPECT_EQ(co.setpoint, c.initial_position);
  EXPECT_NE(co.result.status, ErrorCode::kOk);
}

TEST(ChameleonVehicle, SensingOutcomeCountsAndScoresTheValidEstimates) {
  VehicleConfig c = OneCameraConfig(0.05);
  const std::vector<Vec3> truth = {Vec3(10.0, 0.0, 0.0), Vec3(0.0, 20.0, 0.0), Vec3(-5.0, -5.0, 0.0)};
  c.base.focal_m = {0.05, 0.05, 0.05};  // the metrics' problem: one focal length per target
  std::vector<TargetEstimate> est(3);
  est[0].source = EstimateSource::kTracking;
  est[0].camera = 0;
  est[0].position = Vec3(10.0, 0.3, 0.0);  // 0.3 m off
  est[1].source = EstimateSource::kCentral;
  est[1].position = Vec3(0.0, 21.5, 0.0);  // 1.5 m off: the worst
  // est[2] invalid: its (NaN) position must not reach the error
  const Vec3 position(1.0, 2.0, 60.0);
  const SensingOutcome o = EvaluateSensing(c, truth, position, est);
  EXPECT_EQ(o.geolocated, 2);
  EXPECT_EQ(o.tracking, 1);
  EXPECT_NEAR(o.max_geolocation_error_m, 1.5, 1e-12);
  // The metrics are those of the vehicle's position on the TRUE targets: moving the estimates
  // changes nothing, moving the vehicle does.
  est[1].position = Vec3(0.0, 40.0, 0.0);
  const SensingOutcome moved_estimate = EvaluateSensing(c, truth, position, est);
  EXPECT_EQ(moved_estimate.truth_metrics.mean_j, o.truth_metrics.mean_j);
  EXPECT_EQ(moved_estimate.truth_metrics.max_j, o.truth_metrics.max_j);
  const SensingOutcome moved_vehicle = EvaluateSensing(c, truth, Vec3(80.0, 2.0, 60.0), est);
  EXPECT_NE(moved_vehicle.truth_metrics.max_j, o.truth_metrics.max_j);
  EXPECT_TRUE(std::isfinite(o.truth_metrics.mean_j) && o.truth_metrics.mean_j > 0.0);
  // The cheap part alone: the same counts and error, no metrics.
  const SensingOutcome scored = ScoreEstimates(truth, est);
  EXPECT_EQ(scored.geolocated, moved_estimate.geolocated);
  EXPECT_EQ(scored.tracking, moved_estimate.tracking);
  EXPECT_EQ(scored.max_geolocation_error_m, moved_estimate.max_geolocation_error_m);
  EXPECT_NEAR(scored.max_geolocation_error_m, 20.0, 1e-12);
}

TargetReport Report(VehicleId source, Vec2 p, Mat2 cov, std::int64_t stamp_ns = 0) {
  TargetReport r;
  r.source = source;
  r.stamp_ns = stamp_ns;
  r.position = p;
  r.position_covariance = cov;
  r.variance_m2 = cov.diagonal().maxCoeff();
  return r;
}

TEST(ChameleonVehicle, ControlFusesReportsOfSeveralVehicles) {
  VehicleConfig c = OneCameraConfig(0.05);
  ControlState cs;
  const TargetReport a = Report(1, Vec2(10.0, 0.0), Mat2::Identity());
  const TargetReport b = Report(2, Vec2(20.0, 0.0), 3.0 * Mat2::Identity());
  const auto co1 = ControlStep(c, 1, {a, b}, &cs);
  ControlState cs2;
  const auto co2 = ControlStep(c, 1, {b, a}, &cs2);  // arrival order does not matter
  ASSERT_TRUE(co1.setpoint.allFinite());
  EXPECT_EQ(co1.setpoint, co2.setpoint);
  EXPECT_NEAR(co1.setpoint.x(), 12.5, 1e-6);  // inverse-variance mean
}

TEST(ChameleonVehicle, AnisotropicReportsFuseInInformationForm) {
  // A bearing-only estimate precise across x, vague along y, and a chameleon's isotropic one:
  // the fused point takes x from the first and y mostly from the second.
  VehicleConfig c = OneCameraConfig(0.05);
  const TargetReport uav = Report(0, Vec2(0.0, 0.0), Vec2(0.01, 100.0).asDiagonal());
  const TargetReport cham = Report(1, Vec2(4.0, 4.0), Mat2::Identity());
  ControlState cs;
  const auto co = ControlStep(c, 1, {uav, cham}, &cs);
  ASSERT_EQ(co.targets_used.size(), 1u);
  // x: (0/0.01 + 4/1) / (100 + 1) = 0.0396; y: (0/100 + 4/1) / (0.01 + 1) = 3.9604.
  const Vec2 fused(4.0 / 101.0, 4.0 / 1.01);
  // The solver places the vehicle over the single target: its x, y are the fused point.
  EXPECT_NEAR(co.setpoint.x(), fused.x(), 1e-3);
  EXPECT_NEAR(co.setpoint.y(), fused.y(), 1e-3);
}

TEST(ChameleonVehicle, PredictReportUsesTheVelocityAndGrowsTheCovariance) {
  TargetReport r = Report(0, Vec2(1.0, 2.0), Mat2::Identity(), 1'000'000'000);
  EXPECT_TRUE(PredictReport(r, 1'000'000'000).has_value());
  EXPECT_FALSE(PredictReport(r, 1'500'000'000).has_value()) << "no velocity: unknown elsewhere in time";
  r.has_velocity = true;
  r.velocity = Vec2(2.0, -4.0);
  r.velocity_covariance = 0.25 * Mat2::Identity();
  r.position_velocity_covariance = 0.1 * Mat2::Identity();
  const auto p = PredictReport(r, 1'500'000'000);  // dt = 0.5 s
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->position.x(), 2.0, 1e-12);
  EXPECT_NEAR(p->position.y(), 0.0, 1e-12);
  // 1 + 2 * 0.5 * 0.1 + 0.25 * 0.25 = 1.1625
  EXPECT_NEAR(p->position_covariance(0, 0), 1.1625, 1e-12);
  EXPECT_NEAR(p->position_covariance(0, 1), 0.0, 1e-12);
  EXPECT_EQ(p->stamp_ns, 1'500'000'000);
}

TEST(ChameleonVehicle, PeerReportsPickTheNewestNotAfterTheConsumersTime) {
  PeerReports peers;
  auto at = [](double t_s, double x) {
    TargetReport r = Report(3, Vec2(x, 0.0), Mat2::Identity(), static_cast<std::int64_t>(std::llround(t_s * 1e9)));
    r.has_velocity = true;
    r.velocity = Vec2(1.0, 0.0);
    return r;
  };
  EXPECT_FALSE(peers.Reached(3, 0, 500'000'000));
  EXPECT_FALSE(peers.At(3, 0, 500'000'000).has_value());
  for (double t : {0.40, 0.45}) peers.Add(at(t, 10.0 * t));
  EXPECT_FALSE(peers.Reached(3, 0, 500'000'000)) << "nothing stamped >= 0.5 s yet";
  peers.Add(at(0.55, 5.5));  // arrives out of step with the consumer: must not be used at 0.5 s
  EXPECT_TRUE(peers.Reached(3, 0, 500'000'000));
  EXPECT_FALSE(peers.Reached(3, 1, 500'000'000)) << "per target";
  const auto r = peers.At(3, 0, 500'000'000);
  ASSERT_TRUE(r.has_value());
  EXPECT_NEAR(r->position.x(), 4.5 + 0.05, 1e-9) << "the 0.45 s report moved 0.05 s at 1 m/s";
  // An invalid (no estimate) report newest <= t means "lost it", not "use an older one".
  TargetReport lost;
  lost.source = 3;
  lost.stamp_ns = 1'000'000'000;
  peers.Add(lost);
  const auto r2 = peers.At(3, 0, 1'000'000'000);
  ASSERT_TRUE(r2.has_value());
  EXPECT_FALSE(r2->position.allFinite());
}

// scenarios/chameleon/shared-eight.toml: target 0 is out of sight from the start. Alone the
// chameleon never geolocates it; given a shared estimate of it (as a bearing-only swarm sends),
// it positions for all three targets and its own cameras find target 0.
TEST(ChameleonVehicle, SharedEstimateBringsAnUnseenTargetIntoView) {
  ChameleonScenario sc;
  std::string why;
  ASSERT_TRUE(Load(ScenarioPath("shared-eight.toml"), &sc, &why)) << why;
  ASSERT_TRUE(sc.targets[0].motion.has_value());
  for (const auto& r : RunInProcess(sc, sc.steps)) EXPECT_EQ(r.geolocated, 2) << "step " << r.step;

  SensingState s = InitialSensingState(sc.vehicle, 3);
  ControlState cs;
  int first_seen = -1;
  for (int k = 0; k < sc.steps; ++k) {
    const auto truth = sc.TruthAt(k);
    const auto est = SensingStep(sc.vehicle, truth, &s);
    if (first_seen < 0 && est[0].valid()) first_seen = k;
    auto reports = ToReports(sc.vehicle.vehicle, static_cast<std::uint64_t>(k), sc.vehicle.dt_s, est);
    TargetReport shared = Report(100, truth[0].head<2>() + Vec2(0.3, -0.2), 0.25 * Mat2::Identity(),
                                 reports.empty() ? 0 : reports.front().stamp_ns);
    shared.target = 0;
    reports.push_back(shared);
    const auto co = ControlStep(sc.vehicle, 3, reports, &cs);
    EXPECT_EQ(co.targets_used.size(), 3u) << "step " << k;
    AdvanceVehicle(sc.vehicle, co.setpoint, &s);
  }
  EXPECT_GE(first_seen, 1) << "target 0 must be out of sight at first";
  EXPECT_LT(first_seen, sc.steps) << "never saw target 0";
  std::cout << "target 0 first geolocated by the chameleon at step " << first_seen << "\n";
}

// §5 Experiment 1, 200 steps, OptUniform, on the simulated vehicle.
TEST(ChameleonVehicle, Experiment1InProcessTracksAllTargets) {
  ChameleonScenario sc;
  std::string why;
  ASSERT_TRUE(Load(ScenarioPath("experiment1.toml"), &sc, &why)) << why;
  ASSERT_EQ(sc.vehicle.strategy, Strategy::kOptUniform);
  const auto run = RunInProcess(sc, sc.steps);
  ASSERT_EQ(run.size(), 200u);
  double max_err = 0.0, mean_j = 0.0;
  for (const auto& r : run) {
    EXPECT_EQ(r.geolocated, 4) << "step " << r.step;
    max_err = std::max(max_err, r.max_geolocation_error_m);
    EXPECT_TRUE(std::isfinite(r.index)) << "step " << r.step;
    EXPECT_GE(r.setpoint.z(), sc.vehicle.base.h_min - 1e-9);
    EXPECT_LE(r.setpoint.z(), sc.vehicle.base.h_max + 1e-9);
    if (r.step >= 20) mean_j += r.truth_metrics.mean_j / 180.0;
  }
  // sigma = 1 pix: ~4-5 cm from the central camera at ~60-70 m, millimetres from the trackers.
  EXPECT_LT(max_err, 0.5) << "max geolocation error " << max_err;
  // After the transient every target is tracked by its own (narrow) camera.
  SensingState s = InitialSensingState(sc.vehicle, 4);
  ControlState cs;
  int tracking_steps = 0;
  for (int k = 0; k < sc.steps; ++k) {
    const auto est = SensingStep(sc.vehicle, sc.TruthAt(k), &s);
    if (k >= 20) {
      for (const auto& e : est) tracking_steps += e.source == EstimateSource::kTracking ? 1 : 0;
    }
    const auto co = ControlStep(sc.vehicle, 4, ToReports(0, static_cast<std::uint64_t>(k), sc.vehicle.dt_s, est), &cs);
    AdvanceVehicle(sc.vehicle, co.setpoint, &s);
  }
  EXPECT_GE(tracking_steps, static_cast<int>(0.95 * 180 * 4)) << tracking_steps;
  // OptUniform minimises the mean J_i: over the run it must beat both naive placements on the very
  // same targets and noise (paper, Experiment 1: the lowest mean J_i of all strategies).
  EXPECT_GT(mean_j, 0.0);
  for (const Strategy naive : {Strategy::kNaiveUniform, Strategy::kNaiveConvexHull}) {
    ChameleonScenario other = sc;
    other.vehicle.strategy = naive;
    double naive_j = 0.0;
    for (const auto& r : RunInProcess(other, other.steps)) {
      if (r.step >= 20) naive_j += r.truth_metrics.mean_j / 180.0;
    }
    EXPECT_LT(mean_j, 0.95 * naive_j) << "OptUniform mean J " << mean_j << " vs " << StrategyName(naive) << " "
                                      << naive_j;
  }
  // Deterministic: the same seed gives the same numbers.
  const auto again = RunInProcess(sc, 50);
  for (std::size_t k = 0; k < again.size(); ++k) {
    EXPECT_EQ(again[k].setpoint, run[k].setpoint);
    EXPECT_EQ(again[k].index, run[k].index);
  }
}

}  // namespace
}  // namespace swarmtrack::chameleon
