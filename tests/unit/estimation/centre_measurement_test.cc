#include <gtest/gtest.h>

#include <cmath>

#include "swarmtrack/estimation/centre_measurement.h"

namespace swarmtrack::estimation {
namespace {

// Vehicle on the orbit at (r, 0) around the origin, camera axis on the centre (yaw = pi), target
// seen at bearing eta: the line of sight leaves (r, 0) with heading pi + eta.
CentreMeasurement Measure(double kappa, double lambda, double r, double eta) {
  CentreMeasurementParams p;
  p.kappa = kappa;
  p.saturation = lambda;
  return ComputeCentreMeasurement(p, Vec2::Zero(), Vec2(r, 0.0), kPi, eta);
}

double DistanceToLine(const Vec2& point, const Vec2& origin, double heading) {
  const Vec2 u(std::cos(heading), std::sin(heading));
  const Vec2 w = point - origin;
  return std::abs(w.x() * u.y() - w.y() * u.x());
}

TEST(CentreMeasurement, SaturatedStepIsLambdaRSinEta) {
  const double r = 15.0;
  for (double eta : {-0.4, -0.1, 0.05, 0.3}) {
    const auto m = Measure(6.0, 0.5, r, eta);
    EXPECT_TRUE(m.saturated);
    EXPECT_NEAR(m.step_m, 0.5 * r * std::abs(std::sin(eta)), 1e-12) << "eta " << eta;
  }
}

TEST(CentreMeasurement, LambdaOneLandsOnTheLineOfSight) {
  for (double eta : {-0.5, -0.2, 0.1, 0.45}) {
    const auto m = Measure(6.0, 1.0, 15.0, eta);
    EXPECT_NEAR(DistanceToLine(m.measure, Vec2(15.0, 0.0), kPi + eta), 0.0, 1e-9) << "eta " << eta;
  }
}

TEST(CentreMeasurement, UnsaturatedStepIsKappaRSinEta) {
  const auto m = Measure(0.3, 1.5, 20.0, 0.2);
  EXPECT_FALSE(m.saturated);
  EXPECT_NEAR(m.step_m, 0.3 * 20.0 * std::sin(0.2), 1e-12);
}

TEST(CentreMeasurement, StepGoesTowardsTheTarget) {
  // Target at (0, 3) seen from (15, 0) with the camera on the origin: to the right of the axis,
  // so the bearing is negative (clockwise).
  const Vec2 target(0.0, 3.0);
  const double wrapped = std::remainder(std::atan2(3.0, -15.0) - kPi, 2.0 * kPi);
  ASSERT_LT(wrapped, 0.0);
  const auto m = Measure(6.0, 1.0, 15.0, wrapped);
  EXPECT_LT((m.measure - target).norm(), target.norm());
  EXPECT_GT(m.measure.y(), 0.0);
}

TEST(CentreMeasurement, ZeroBearingKeepsTheCentre) {
  const auto m = Measure(6.0, 1.0, 15.0, 0.0);
  EXPECT_NEAR(m.measure.norm(), 0.0, 1e-12);
}

TEST(CentreMeasurement, ValidatesParameters) {
  CentreMeasurementParams p;
  std::string why;
  p.saturation = 2.0;
  EXPECT_FALSE(p.IsValid(&why));
  EXPECT_NE(why.find("saturation"), std::string::npos);
  p.saturation = 1.0;
  p.kappa = -1.0;
  EXPECT_FALSE(p.IsValid(&why));
  EXPECT_NE(why.find("kappa"), std::string::npos);
}

}  // namespace
}  // namespace swarmtrack::estimation
