#include "swarmtrack/videography/mpc.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

namespace swarmtrack::videography {
namespace {

// A shot seen from a static target at the origin (heading 0): 30° up, in front, 4 m.
Shot FrontShot() {
  Shot s;
  s.theta_rad = DegToRad(30);
  s.psi_rad = 0.0;
  s.rho_m = 4.0;
  s.t0_s = 0;
  s.tf_s = 100;
  s.tau_s = 10;
  return s;
}

const Vec3 kTarget(0, 0, 0.15);

MpcRequest StaticRequest(const MpcParams& p, const DroneState& x, const DroneInput& u_prev, const Shot& shot,
                         bool in_shot, const Vec3& reference = Vec3::Zero()) {
  MpcRequest r;
  r.x0 = x;
  r.u_prev = u_prev;
  for (int k = 0; k < p.horizon; ++k) {
    MpcStepReference s;
    s.in_shot = in_shot;
    s.shot = shot;
    s.reference = reference;
    s.target = kTarget;
    s.target_heading_rad = 0.0;
    r.steps.push_back(s);
  }
  return r;
}

struct Closed {
  DroneState x{};
  DroneInput u{};
  int iterations = 0;
  int budget_cuts = 0;
  double min_obstacle_m = std::numeric_limits<double>::infinity();
  double min_other_m = std::numeric_limits<double>::infinity();
};

// Runs the MPC in closed loop on the same model for `steps` steps.
Closed Fly(ViewpointMpc& mpc, DroneState x, int steps, const Shot& shot, bool in_shot, const Vec3& reference,
           const std::vector<Ellipsoid>* obstacles, const std::vector<Vec3>& other = {}) {
  const MpcParams& p = mpc.params();
  Closed c;
  c.x = x;
  for (int i = 0; i < steps; ++i) {
    MpcRequest r = StaticRequest(p, c.x, c.u, shot, in_shot, reference);
    r.obstacles = obstacles;
    if (!other.empty()) r.others.push_back(other);
    const MpcResult res = mpc.Solve(r);
    EXPECT_NE(res.status, MpcStatus::kFailed) << res.message;
    EXPECT_NE(res.status, MpcStatus::kInvalidInput) << res.message;
    const auto lo = p.model.InputLower(), hi = p.model.InputUpper();
    for (const DroneInput& uk : res.inputs) {
      for (std::size_t j = 0; j < uk.size(); ++j) {
        EXPECT_GE(uk[j], lo[j] - 1e-12) << "input " << j;
        EXPECT_LE(uk[j], hi[j] + 1e-12) << "input " << j;
      }
    }
    c.iterations += res.iterations;
    c.budget_cuts += res.status == MpcStatus::kBudgetCut ? 1 : 0;
    c.u = res.inputs[0];
    DroneState next{};
    DroneStep(p.model, c.x.data(), c.u.data(), p.dt_s, next.data());
    c.x = next;
    const Vec3 pos(c.x[0], c.x[1], c.x[2]);
    if (obstacles != nullptr) {
      for (const Ellipsoid& o : *obstacles) c.min_obstacle_m = std::min(c.min_obstacle_m, o.DistanceOutside(pos));
    }
    if (!other.empty()) c.min_other_m = std::min(c.min_other_m, (pos - other.front()).norm());
  }
  return c;
}

Vec3 Position(const DroneState& x) { return {x[0], x[1], x[2]}; }

TEST(DroneModel, StepMatchesHandComputedValues) {
  DroneModelParams m;
  m.drag_per_s = 0.0;
  const DroneState x{1, 2, 3, 0, 0, kPi / 2};            // facing +y (north)
  const DroneInput u{0, DegToRad(10), 0.5, -0.4, 0, 0};  // nose down 10°: accelerate forward
  DroneState n{};
  DroneStep(m, x.data(), u.data(), 0.1, n.data());
  const double a = 9.81 * std::tan(DegToRad(10));
  EXPECT_NEAR(n[0], 1.0, 1e-12);
  EXPECT_NEAR(n[1], 2.0 + 0.5 * 0.01 * a, 1e-12);
  EXPECT_NEAR(n[2], 3.0 - 0.04, 1e-12);
  EXPECT_NEAR(n[3], 0.0, 1e-12);
  EXPECT_NEAR(n[4], 0.1 * a, 1e-12);
  EXPECT_NEAR(n[5], kPi / 2 + 0.05, 1e-12);
  // Roll right (positive) accelerates to the right of the heading: facing north, that is +x.
  const DroneInput roll{DegToRad(10), 0, 0, 0, 0, 0};
  DroneStep(m, x.data(), roll.data(), 0.1, n.data());
  EXPECT_NEAR(n[3], 0.1 * a, 1e-12);
  EXPECT_NEAR(n[4], 0.0, 1e-12);
}

TEST(DroneModel, StepJacobianStepsLikeDroneStepBitForBit) {
  const unsigned seed = 8102;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  const DroneModelParams m;
  for (int trial = 0; trial < 100; ++trial) {
    const double x[6] = {uni(rng), uni(rng), 2 + uni(rng), 2 * uni(rng), 2 * uni(rng), 4 * uni(rng)};
    const double u[6] = {0.3 * uni(rng), 0.3 * uni(rng), uni(rng), uni(rng), uni(rng), uni(rng)};
    double a[36], b[36], n1[6], n2[6];
    DroneStep(m, x, u, 0.1, n1);
    DroneStepJacobian(m, x, u, 0.1, n2, a, b);
    for (int i = 0; i < 6; ++i) EXPECT_EQ(n1[i], n2[i]) << "seed " << seed << " trial " << trial << " state " << i;
  }
}

TEST(DroneModel, CameraLooksAlongYawPlusPanTiltedDown) {
  const double p[3] = {0, 0, 2};
  const double t[3] = {3, 3, 2 - 3 * std::sqrt(2.0) * std::tan(DegToRad(25))};
  double c[3];
  // Yaw 30° + pan 15° = 45° (towards the target), tilt 25° down: the target is on the optical axis.
  CameraFrameVector(p, DegToRad(30), DegToRad(25), DegToRad(15), t, c);
  EXPECT_NEAR(c[0], 0.0, 1e-12);
  EXPECT_NEAR(c[1], 0.0, 1e-12);
  EXPECT_GT(c[2], 0.0);
  EXPECT_NEAR(CImage(Vec3(c[0], c[1], c[2]), 0, 0), 0.0, 1e-12);
  // A target to the right of the axis has camera x > 0, one below it camera y > 0.
  const double right[3] = {3 + 1, 3 - 1, t[2]};
  CameraFrameVector(p, DegToRad(30), DegToRad(25), DegToRad(15), right, c);
  EXPECT_GT(c[0], 0.5);
  const double below[3] = {3, 3, t[2] - 1};
  CameraFrameVector(p, DegToRad(30), DegToRad(25), DegToRad(15), below, c);
  EXPECT_GT(c[1], 0.5);
}

TEST(ViewpointMpc, ConvergesToAStaticViewpoint) {
  MpcParams p;
  ViewpointMpc mpc(p);
  const Shot shot = FrontShot();
  const Closed c = Fly(mpc, DroneState{-3, 3, 1.5, 0, 0, 0.3}, 150, shot, true, Vec3::Zero(), nullptr);
  const Vec3 pos = Position(c.x);
  const Vec3 r_ct = kTarget - pos;
  const Vec3 x_star = kTarget + shot.rho_m * DesiredDirection(shot, 0.0);
  EXPECT_LT(CScale(r_ct, shot.rho_m), 0.1) << pos.transpose();
  EXPECT_LT(CAngle(r_ct, DesiredDirection(shot, 0.0)), 0.05) << pos.transpose();
  EXPECT_LT((pos - x_star).norm(), 0.25) << pos.transpose() << " vs " << x_star.transpose();
  double cam[3];
  const double tgt[3] = {kTarget.x(), kTarget.y(), kTarget.z()};
  CameraFrameVector(c.x.data(), c.x[5], c.u[4], c.u[5], tgt, cam);
  EXPECT_LT(CImage(Vec3(cam[0], cam[1], cam[2]), 0, 0), 0.03);
  EXPECT_LT(std::hypot(c.x[3], c.x[4]), 0.05);  // at rest
}

TEST(ViewpointMpc, BetweenShotsFollowsTheReferenceAndKeepsTheTargetInTheImage) {
  MpcParams p;
  ViewpointMpc mpc(p);
  const Vec3 ref(2, -4, 2.5);
  const Closed c = Fly(mpc, DroneState{-3, 3, 1.5, 0, 0, 0.0}, 150, FrontShot(), false, ref, nullptr);
  EXPECT_LT((Position(c.x) - ref).norm(), 0.2) << Position(c.x).transpose();
  double cam[3];
  const double tgt[3] = {kTarget.x(), kTarget.y(), kTarget.z()};
  CameraFrameVector(c.x.data(), c.x[5], c.u[4], c.u[5], tgt, cam);
  EXPECT_LT(CImage(Vec3(cam[0], cam[1], cam[2]), 0, 0), 0.03);
}

TEST(ViewpointMpc, RespectsTheSpeedLimitOnALongTransit) {
  MpcParams p;
  ViewpointMpc mpc(p);
  const MpcParams& q = mpc.params();
  DroneState x{-10, 0, 2, 0, 0, 0};
  DroneInput u{};
  double vmax = 0;
  for (int i = 0; i < 80; ++i) {
    const MpcResult r = mpc.Solve(StaticRequest(q, x, u, FrontShot(), false, Vec3(10, 0, 2)));
    u = r.inputs[0];
    DroneState n{};
    DroneStep(q.model, x.data(), u.data(), q.dt_s, n.data());
    x = n;
    vmax = std::max(vmax, std::hypot(x[3], x[4]));
  }
  EXPECT_GT(vmax, 0.8 * q.model.max_speed_mps);   // it does hurry
  EXPECT_LT(vmax, q.model.max_speed_mps + 0.15);  // soft limit: the hinge lets it over by little
}

TEST(ViewpointMpc, KeepsClearOfAnObstacleThatHoldsTheViewpoint) {
  MpcParams p;
  ViewpointMpc mpc(p);
  const Shot shot = FrontShot();
  // The ideal viewpoint x* = (3.46, 0, 2.15) lies inside this ellipsoid.
  const std::vector<Ellipsoid> obstacles = {Ellipsoid::FromYaw(Vec3(3.5, 0, 2), Vec3(0.8, 0.8, 2.5), 0.0)};
  ASSERT_TRUE(obstacles[0].Contains(kTarget + shot.rho_m * DesiredDirection(shot, 0.0)));
  const Closed c = Fly(mpc, DroneState{-3, 3, 1.5, 0, 0, 0.0}, 150, shot, true, Vec3::Zero(), &obstacles);
  EXPECT_GT(c.min_obstacle_m, 0.8 * p.obstacle_margin_m);
  // It still films: the target is not occluded at the end.
  EXPECT_NEAR(COcclusion(Position(c.x), kTarget, obstacles), 0.0, 1e-9);
}

TEST(ViewpointMpc, KeepsTheSafetyRadiusFromAnotherDronesPrediction) {
  MpcParams p;
  ViewpointMpc mpc(p);
  const Shot shot = FrontShot();
  const Vec3 x_star = kTarget + shot.rho_m * DesiredDirection(shot, 0.0);
  const std::vector<Vec3> other(static_cast<std::size_t>(p.horizon), x_star);  // another drone parked there
  const Closed c = Fly(mpc, DroneState{-3, 3, 1.5, 0, 0, 0.0}, 150, shot, true, Vec3::Zero(), nullptr, other);
  EXPECT_GT(c.min_other_m, 0.9 * p.safety_radius_m);
  EXPECT_LT((Position(c.x) - x_star).norm(), 2.0 * p.safety_radius_m);  // as near as allowed, not fled
}

TEST(ViewpointMpc, WarmStartNeedsFewerIterations) {
  MpcParams warm;
  warm.max_iterations = 100;
  MpcParams cold = warm;
  cold.warm_start = false;
  ViewpointMpc a(warm), b(cold);
  const DroneState x0{-3, 3, 1.5, 0, 0, 0.0};
  const Closed cw = Fly(a, x0, 60, FrontShot(), true, Vec3::Zero(), nullptr);
  const Closed cc = Fly(b, x0, 60, FrontShot(), true, Vec3::Zero(), nullptr);
  EXPECT_LT(cw.iterations, cc.iterations / 2) << "warm " << cw.iterations << " cold " << cc.iterations;
}

TEST(ViewpointMpc, AnIterationBudgetCutIsReportedAndItsIterateUsed) {
  MpcParams p;
  p.max_iterations = 1;
  ViewpointMpc mpc(p);
  const MpcRequest r = StaticRequest(p, DroneState{-3, 3, 1.5, 0, 0, 0.0}, DroneInput{}, FrontShot(), true);
  const MpcResult res = mpc.Solve(r);
  EXPECT_EQ(res.status, MpcStatus::kBudgetCut) << res.message;
  EXPECT_EQ(res.iterations, 1);
  EXPECT_LT(res.cost, res.initial_cost);
  EXPECT_NEAR(MpcCost(p, r, res.inputs), res.cost, 1e-9 * (1 + res.cost));
  EXPECT_EQ(res.states.size(), static_cast<std::size_t>(p.horizon + 1));
}

TEST(ViewpointMpc, AWallClockBudgetCutIsReported) {
  MpcParams p;
  p.max_iterations = 1000;
  p.max_wall_s = 1e-6;  // shorter than one iteration on any host
  ViewpointMpc mpc(p);
  const MpcResult res = mpc.Solve(StaticRequest(p, DroneState{-3, 3, 1.5, 0, 0, 0.0}, DroneInput{}, FrontShot(), true));
  EXPECT_EQ(res.status, MpcStatus::kBudgetCut) << res.message;
}

TEST(ViewpointMpc, BadRequestsAreNamed) {
  MpcParams p;
  ViewpointMpc mpc(p);
  MpcRequest r = StaticRequest(p, DroneState{0, 0, 2, 0, 0, 0}, DroneInput{}, FrontShot(), true);
  r.x0[2] = std::nan("");
  MpcResult res = mpc.Solve(r);
  EXPECT_EQ(res.status, MpcStatus::kInvalidInput);
  EXPECT_NE(res.message.find("x0[2]"), std::string::npos) << res.message;
  EXPECT_EQ(res.inputs.size(), static_cast<std::size_t>(p.horizon));  // hover, usable
  r = StaticRequest(p, DroneState{0, 0, 2, 0, 0, 0}, DroneInput{}, FrontShot(), true);
  r.steps.pop_back();
  EXPECT_NE(mpc.Solve(r).message.find("steps"), std::string::npos);
  r = StaticRequest(p, DroneState{0, 0, 2, 0, 0, 0}, DroneInput{}, FrontShot(), true);
  r.others.push_back(std::vector<Vec3>(3, Vec3::Zero()));
  EXPECT_NE(mpc.Solve(r).message.find("others[0]"), std::string::npos);
  r = StaticRequest(p, DroneState{0, 0, 2, 0, 0, 0}, DroneInput{}, FrontShot(), true);
  r.steps[4].shot.rho_m = -1;
  EXPECT_NE(mpc.Solve(r).message.find("steps[4].shot.rho_m"), std::string::npos);
  MpcParams bad = p;
  bad.horizon = 1;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("horizon"), std::string::npos);
  bad = p;
  bad.weights.image = -1;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("weights.image"), std::string::npos);
}

// The solver's Jacobian (chained per step through the state's sensitivity) against automatic
// differentiation over the whole horizon, on random requests that mix shot and transit steps with
// active obstacle, occlusion, collision, speed and altitude slacks.
TEST(ViewpointMpc, ChainedJacobianEqualsWholeHorizonAutodiff) {
  const unsigned seed = 8101;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  int active_slack_rows = 0;
  for (int trial = 0; trial < 20; ++trial) {
    SCOPED_TRACE("seed " + std::to_string(seed) + " trial " + std::to_string(trial));
    MpcParams p;
    p.input_knot_steps = 1 + trial % 3;  // 1, 2, 3 (3 leaves a partial last interval at N = 20)
    const std::vector<Ellipsoid> obstacles = {
        Ellipsoid::FromYaw(Vec3(1.5 + 0.3 * uni(rng), 0.3 * uni(rng), 1.5), Vec3(0.8, 0.5, 2.0), uni(rng)),
        Ellipsoid::FromYaw(Vec3(-1.0, 1.0 + 0.3 * uni(rng), 1.0), Vec3(0.5, 0.9, 1.5), uni(rng))};
    // Fast, low, near the first obstacle: the speed, altitude and clearance hinges act.
    const DroneState x0{1.5 + 1.2 * uni(rng), 1.0 * uni(rng), 0.6 + 0.1 * uni(rng),
                        2.5 * uni(rng),       2.5 * uni(rng), kPi * uni(rng)};
    const DroneInput u_prev{0.2 * uni(rng), 0.2 * uni(rng), 0.5 * uni(rng), 0.5 * uni(rng), 0.3, 0.1 * uni(rng)};
    MpcRequest r = StaticRequest(p, x0, u_prev, FrontShot(), true);
    r.obstacles = &obstacles;
    std::vector<Vec3> other;
    for (int k = 0; k < p.horizon; ++k) {
      MpcStepReference& st = r.steps[static_cast<std::size_t>(k)];
      st.in_shot = (k / 5 + trial) % 2 == 0;
      st.reference = Vec3(2 * uni(rng), 2 * uni(rng), 1.5);
      st.target = Vec3(4.0 + 0.1 * k, 0.5 * uni(rng), 0.15);
      st.target_heading_rad = 0.05 * k;
      other.push_back(Vec3(x0[0] + 0.5 * uni(rng), x0[1] + 0.5 * uni(rng), x0[2]));
    }
    r.others.push_back(other);
    const auto lo = p.model.InputLower(), hi = p.model.InputUpper();
    const int knots = (p.horizon - 1 + p.input_knot_steps - 1) / p.input_knot_steps + 1;
    std::vector<double> u;
    for (int j = 0; j < knots; ++j) {
      for (std::size_t i = 0; i < lo.size(); ++i) u.push_back(lo[i] + (hi[i] - lo[i]) * 0.5 * (1.0 + uni(rng)));
    }
    MpcLinearization chained, autodiff;
    ASSERT_TRUE(MpcLinearize(p, r, u, MpcJacobianMethod::kChained, &chained));
    ASSERT_TRUE(MpcLinearize(p, r, u, MpcJacobianMethod::kWholeHorizonAutodiff, &autodiff));
    ASSERT_EQ(chained.rows, autodiff.rows);
    ASSERT_EQ(chained.cols, 6 * knots);
    for (std::size_t i = 0; i < chained.residuals.size(); ++i) {
      ASSERT_NEAR(chained.residuals[i], autodiff.residuals[i], 1e-12 * (1 + std::abs(autodiff.residuals[i])))
          << "row " << i;
    }
    for (std::size_t i = 0; i < chained.jacobian.size(); ++i) {
      ASSERT_NEAR(chained.jacobian[i], autodiff.jacobian[i], 1e-9 * (1 + std::abs(autodiff.jacobian[i])))
          << "row " << i / static_cast<std::size_t>(chained.cols) << " col "
          << i % static_cast<std::size_t>(chained.cols);
    }
    // The solver's rows (the inputs' rows in square-root form) hold the cost as written per step.
    std::vector<DroneInput> per_step(static_cast<std::size_t>(p.horizon));
    for (int k = 0; k < p.horizon; ++k) {
      const int j = k / p.input_knot_steps, rem = k % p.input_knot_steps;
      const double f = static_cast<double>(rem) / p.input_knot_steps;
      for (int i = 0; i < 6; ++i) {
        const double a = u[static_cast<std::size_t>(6 * j + i)];
        per_step[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)] =
            rem == 0 ? a : (1 - f) * a + f * u[static_cast<std::size_t>(6 * (j + 1) + i)];
      }
    }
    double half_sum = 0.0;
    for (double v : chained.residuals) half_sum += 0.5 * v * v;
    EXPECT_NEAR(half_sum, MpcCost(p, r, per_step), 1e-9 * (1 + half_sum));
    ASSERT_EQ(chained.row_info.size(), chained.residuals.size());
    for (std::size_t i = 0; i < chained.residuals.size(); ++i) {
      const MpcTerm t = chained.row_info[i].term;
      const bool slack = t == MpcTerm::kSpeed || t == MpcTerm::kAltitude || t == MpcTerm::kClearance ||
                         t == MpcTerm::kCollision || t == MpcTerm::kOcclusion;
      active_slack_rows += slack && chained.residuals[i] != 0.0 ? 1 : 0;
      // Rows left out are those of the other mode: no reference-path row in a shot, no shot row outside.
      if (chained.row_info[i].step < 0) continue;  // the inputs' rows over the whole horizon
      const bool in_shot = r.steps[static_cast<std::size_t>(chained.row_info[i].step)].in_shot;
      EXPECT_FALSE(in_shot && t == MpcTerm::kReference) << "row " << i;
      EXPECT_FALSE(!in_shot && (t == MpcTerm::kScale || t == MpcTerm::kAngle || t == MpcTerm::kOcclusion))
          << "row " << i;
    }
  }
  EXPECT_GT(active_slack_rows, 50) << "the slacks must act for the check to mean something";
  MpcLinearization bad;
  EXPECT_FALSE(MpcLinearize(MpcParams(), StaticRequest(MpcParams(), DroneState{}, DroneInput{}, FrontShot(), true),
                            std::vector<double>(5, 0.0), MpcJacobianMethod::kChained, &bad));
}

TEST(PredictTarget, ConstantSpeedAndTurnRateInTheBodyFrame) {
  std::vector<Vec3> p;
  std::vector<double> h;
  PredictTarget(Vec3(1, 2, 0.1), 0.0, 1.0, 0.0, 10, 0.1, &p, &h);
  EXPECT_TRUE(p.back().isApprox(Vec3(2, 2, 0.1), 1e-12));
  // A full circle of radius v/ω comes back to the start.
  const double w = 2 * kPi / 10.0;  // one turn in 10 s
  PredictTarget(Vec3::Zero(), 0.0, 1.0, w, 100, 0.1, &p, &h);
  EXPECT_LT(p.back().norm(), 1e-3);
  EXPECT_NEAR(p[49].y(), 2.0 / w, 1e-2);  // half a turn: across the diameter
}

}  // namespace
}  // namespace swarmtrack::videography
