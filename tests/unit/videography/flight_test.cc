#include "swarmtrack/videography/flight.h"

#include <gtest/gtest.h>

#include <cstdlib>

#include "swarmtrack/test_support/result.h"
#include "swarmtrack/videography/scenario.h"

namespace swarmtrack::videography {
namespace {

std::string Scenario(const char* name) {
  const char* s = std::getenv("SWARMTRACK_SOURCE_DIR");
  return std::string(s != nullptr ? s : ".") + "/scenarios/videography/" + name;
}

// The overlap scenario's first 40 s: shot 1, then shots 2 and 3 at the same time on two drones.
class Flight : public ::testing::Test {
 protected:
  void SetUp() override {
    auto loaded = LoadVideographyScenario(Scenario("overlap-team.toml"), {"mpc.max_iterations=4"});
    ASSERT_TRUE(test::Ok(loaded));
    s_ = std::move(loaded).value();
    IlpOptions io;
    auto planned = PlanShots(s_, io);
    ASSERT_TRUE(test::Ok(planned));
    plan_ = std::move(planned).value();
    ASSERT_EQ(plan_.result.status, AssignmentStatus::kOptimal);
    fp_.mpc = s_.mpc;
    fp_.duration_s = 40.0;
  }
  VideographyScenario s_;
  Plan plan_;
  FlightParams fp_;
};

TEST_F(Flight, FilmsTheAssignedShotsWithoutCollisions) {
  TrialResult r;
  auto flown_r = FlyTrial(s_, plan_, fp_, 0, true);
  ASSERT_TRUE(test::Ok(flown_r));
  r = std::move(flown_r).value();
  ASSERT_EQ(r.shots.size(), plan_.result.assignment.size());
  EXPECT_EQ(r.solves, 2 * 400);
  EXPECT_EQ(r.failures, 0);
  EXPECT_GT(r.min_obstacle_clearance_m, 0.0);                    // never inside an obstacle
  EXPECT_GT(r.min_separation_m, 0.5 * fp_.mpc.safety_radius_m);  // the drones kept apart
  int flown = 0;
  for (const ShotOutcome& o : r.shots) {
    if (o.end_s > fp_.duration_s) {
      EXPECT_EQ(o.steps, 0) << "shot " << o.shot + 1 << " ends after the flight";
      continue;
    }
    ++flown;
    EXPECT_GT(o.steps, 0);
    // The viewpoint is near the shot's (ψ, θ, ρ) while it is filmed, and mostly unoccluded.
    EXPECT_LT(o.rho_error_m, 1.5) << "shot " << o.shot + 1;
    EXPECT_LT(o.theta_error_deg, 15.0) << "shot " << o.shot + 1;
    EXPECT_LT(o.psi_error_deg, 30.0) << "shot " << o.shot + 1;
    EXPECT_LT(o.occluded_fraction, 0.5) << "shot " << o.shot + 1;
  }
  EXPECT_EQ(flown, 3);
  ASSERT_EQ(r.trace.size(), 2u);
  EXPECT_EQ(r.trace[0].size(), 401u);
}

TEST_F(Flight, IsDeterministicAndTrialsDiffer) {
  fp_.duration_s = 8.0;
  TrialResult a, b, c;
  auto flown_a = FlyTrial(s_, plan_, fp_, 0, true);
  ASSERT_TRUE(test::Ok(flown_a));
  a = std::move(flown_a).value();
  auto flown_b = FlyTrial(s_, plan_, fp_, 0, true);
  ASSERT_TRUE(test::Ok(flown_b));
  b = std::move(flown_b).value();
  auto flown_c = FlyTrial(s_, plan_, fp_, 1, true);
  ASSERT_TRUE(test::Ok(flown_c));
  c = std::move(flown_c).value();
  ASSERT_EQ(a.trace[0].size(), b.trace[0].size());
  for (std::size_t k = 0; k < a.trace[0].size(); ++k) {
    EXPECT_EQ(a.trace[0][k].position, b.trace[0][k].position) << k;  // bit for bit
  }
  EXPECT_NE(a.target.xy.back(), c.target.xy.back());  // another lap of the car
}

TEST_F(Flight, DronesOnThreadsFlyTheSameBitsAsInTurn) {
  fp_.duration_s = 12.0;  // covers shot 1 and the start of the overlapping shots 2 and 3
  FlightParams in_turn = fp_;
  in_turn.parallel_drones = false;
  fp_.parallel_drones = true;
  TrialResult a, b;
  auto flown_a = FlyTrial(s_, plan_, fp_, 0, true);
  ASSERT_TRUE(test::Ok(flown_a));
  a = std::move(flown_a).value();
  auto flown_b = FlyTrial(s_, plan_, in_turn, 0, true);
  ASSERT_TRUE(test::Ok(flown_b));
  b = std::move(flown_b).value();
  ASSERT_EQ(a.trace.size(), b.trace.size());
  for (std::size_t d = 0; d < a.trace.size(); ++d) {
    ASSERT_EQ(a.trace[d].size(), b.trace[d].size());
    for (std::size_t k = 0; k < a.trace[d].size(); ++k) {
      EXPECT_EQ(a.trace[d][k].position, b.trace[d][k].position) << "drone " << d << " step " << k;
    }
  }
  EXPECT_EQ(a.budget_cuts, b.budget_cuts);
  EXPECT_EQ(a.min_separation_m, b.min_separation_m);
}

TEST_F(Flight, RejectsAPlanWithoutAssignment) {
  Plan empty = plan_;
  empty.result.assignment.clear();
  const auto none = FlyTrial(s_, empty, fp_, 0, false);
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().code, static_cast<int>(ErrorCode::kInvalidInput));
  EXPECT_NE(test::Why(none).find("no assignment"), std::string::npos) << test::Why(none);
  fp_.duration_s = -1;
  const std::string why = test::Why(FlyTrial(s_, plan_, fp_, 0, false));
  EXPECT_NE(why.find("duration_s"), std::string::npos) << why;
}

}  // namespace
}  // namespace swarmtrack::videography
