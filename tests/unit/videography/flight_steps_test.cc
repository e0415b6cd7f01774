// The flight's step classes (flight_steps.h): what the in-process flight and the distributed
// services share. The schedule's reference window gives exactly what the full x̃ gives, a peer's
// prediction is shifted by its age, a schedule that does not cover its shot is rejected, and
// DroneControl stepped by hand with one-step-late predictions reproduces FlyTrial exactly.

#include "swarmtrack/videography/flight_steps.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "swarmtrack/test_support/result.h"
#include "swarmtrack/videography/scenario.h"
#include "swarmtrack/videography/wire.h"

namespace swarmtrack::videography {
namespace {

std::string Scenario(const char* name) {
  const char* s = std::getenv("SWARMTRACK_SOURCE_DIR");
  return std::string(s != nullptr ? s : ".") + "/scenarios/videography/" + name;
}

class FlightSteps : public ::testing::Test {
 protected:
  void SetUp() override {
    auto loaded = LoadVideographyScenario(Scenario("overlap-team.toml"), {"mpc.max_iterations=3"});
    ASSERT_TRUE(test::Ok(loaded));
    s_ = std::move(loaded).value();
    auto planned = PlanShots(s_, IlpOptions{});
    ASSERT_TRUE(test::Ok(planned));
    plan_ = std::move(planned).value();
    ASSERT_EQ(plan_.result.status, AssignmentStatus::kOptimal);
  }
  VideographyScenario s_;
  Plan plan_;
};

// The full-grid interpolation the flight used before the schedule held only windows.
Vec3 FullAt(const std::vector<Vec3>& v, double dt, double t) {
  const double x = std::clamp(t / dt, 0.0, static_cast<double>(v.size() - 1));
  const auto k = std::min(static_cast<std::size_t>(x), v.size() - 1);
  if (k + 1 >= v.size()) return v.back();
  const double f = x - static_cast<double>(k);
  return v[k] * (1.0 - f) + v[k + 1] * f;
}

TEST_F(FlightSteps, ScheduleWindowsGiveTheFullReferenceExactly) {
  for (int d = 0; d < s_.drones; ++d) {
    const DroneSchedule sc = ScheduleOf(plan_, d);
    std::string why;
    ASSERT_TRUE(sc.IsValid(s_.shots.size(), &why)) << why;
    ASSERT_FALSE(sc.shots.empty());
    for (std::size_t i = 1; i < sc.shots.size(); ++i) EXPECT_LE(sc.shots[i - 1].end_s, sc.shots[i].start_s);
    int in_shot = 0;
    for (double t = 0.0; t <= s_.target.lap_s; t += 0.05) {
      const ScheduleMode m = ModeAt(sc, t);
      const ScheduledShot& l = sc.shots[m.leg];
      EXPECT_EQ(m.shot, l.shot);
      if (!m.in_shot) continue;
      ++in_shot;
      EXPECT_EQ(m.reference, FullAt(plan_.heuristics[l.shot].reference, plan_.mean.dt_s, t)) << "t = " << t;
    }
    EXPECT_GT(in_shot, 50);
  }
}

TEST_F(FlightSteps, ScheduleThatDoesNotCoverItsShotIsRejected) {
  DroneSchedule sc = ScheduleOf(plan_, 0);
  std::string why;
  ASSERT_TRUE(sc.IsValid(s_.shots.size(), &why)) << why;
  DroneSchedule short_window = sc;
  short_window.shots[0].reference.resize(2);
  EXPECT_FALSE(short_window.IsValid(s_.shots.size(), &why));
  EXPECT_NE(why.find("shots[0].reference"), std::string::npos) << why;
  DroneSchedule unknown = sc;
  unknown.shots[0].shot = 99;
  EXPECT_FALSE(unknown.IsValid(s_.shots.size(), &why));
  EXPECT_NE(why.find("shots[0].shot"), std::string::npos) << why;
  DroneSchedule nan = sc;
  nan.shots[0].reference[1].x() = kNaN;
  EXPECT_FALSE(nan.IsValid(s_.shots.size(), &why));
  DroneSchedule order = ScheduleOf(plan_, 1);
  if (order.shots.size() >= 2) {
    std::swap(order.shots[0], order.shots[1]);
    EXPECT_FALSE(order.IsValid(s_.shots.size(), &why));
  }
}

// What the world hands to `launch --runs K` reads back to the same bits (inf, nan, negative
// zero and values with 17 significant digits included), and a damaged summary is rejected with
// the line named.
TEST(TrialSummary, RoundTripsEveryFieldExactlyAndRejectsDamage) {
  TrialResult r;
  r.min_separation_m = std::numeric_limits<double>::infinity();
  r.min_obstacle_clearance_m = 0.1 + 0.2;
  r.budget_cuts = 3;
  r.failures = 1;
  r.solves = 4;
  r.wall_s = 1.0 / 3.0;
  r.shots.push_back({2, 1, 17.0, 22.5, 1.2345678901234567, -0.0, 3e-300, 0.25, 45});
  r.shots.push_back({0, 0, 0.5, 5.5, kNaN, 2.0, 1.0 / 7.0, 0.0, 0});
  r.solve_ms = {0.125, 1e-9, 7.0 / 3.0, 12.0};
  r.solve_cpu_ms = {0.1, 0.2, kNaN, 11.0};
  const std::string text = TrialSummaryText(r);
  const auto parsed = ParseTrialSummary(text);
  ASSERT_TRUE(test::Ok(parsed)) << text;
  const TrialResult& back = *parsed;
  EXPECT_EQ(TrialSummaryText(back), text);
  const auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  EXPECT_TRUE(same(back.min_separation_m, r.min_separation_m));
  EXPECT_TRUE(same(back.min_obstacle_clearance_m, r.min_obstacle_clearance_m));
  EXPECT_TRUE(same(back.wall_s, r.wall_s));
  EXPECT_EQ(back.budget_cuts, 3);
  EXPECT_EQ(back.failures, 1);
  EXPECT_EQ(back.solves, 4);
  ASSERT_EQ(back.shots.size(), 2u);
  EXPECT_EQ(back.shots[0].shot, 2u);
  EXPECT_EQ(back.shots[0].drone, 1);
  EXPECT_EQ(back.shots[0].steps, 45);
  EXPECT_TRUE(same(back.shots[0].psi_error_deg, r.shots[0].psi_error_deg));
  EXPECT_TRUE(same(back.shots[0].theta_error_deg, -0.0));
  EXPECT_TRUE(same(back.shots[0].rho_error_m, 3e-300));
  EXPECT_TRUE(std::isnan(back.shots[1].psi_error_deg));
  ASSERT_EQ(back.solve_ms.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_TRUE(same(back.solve_ms[i], r.solve_ms[i])) << i;
  EXPECT_TRUE(std::isnan(back.solve_cpu_ms[2]));

  const auto cut = ParseTrialSummary(text.substr(0, text.size() - 4));  // no "end"
  ASSERT_FALSE(cut.ok());
  EXPECT_EQ(cut.error().source, "videography");
  EXPECT_EQ(cut.error().code, static_cast<int>(ErrorCode::kMalformed));
  EXPECT_NE(test::Why(cut).find("truncated"), std::string::npos) << test::Why(cut);
  std::string damaged = text;
  damaged.replace(damaged.find("counts 3"), 8, "counts x");
  const std::string why = test::Why(ParseTrialSummary(damaged));
  EXPECT_NE(why.find("line 4"), std::string::npos) << why;
  EXPECT_NE(why.find("counts"), std::string::npos) << why;
  EXPECT_NE(test::Why(ParseTrialSummary("hello\n")).find("line 1"), std::string::npos);
}

// The sensing step (§IV): constant speed and yaw rate in the target's body frame over the horizon.
// Straight on at yaw rate 0; on the circle of radius v / ω with the heading advancing ω dt per step
// when turning (the midpoint rule's chord is short by (ω dt)² / 24 of a step: 1e-4 here); the
// same bits as PredictTarget; the measured state and the step are carried unchanged.
TEST(TargetSensing, PredictsConstantSpeedAndYawRateOverTheHorizon) {
  MpcParams mp;
  mp.horizon = 20;
  mp.dt_s = 0.1;
  const TargetSensing sensing(mp);
  TargetState m{3.5, Vec3(1.0, -2.0, 0.15), 0.3, 1.5, 0.0};
  TargetPrediction p = sensing.Step(35, m);
  EXPECT_EQ(p.step, 35u);
  EXPECT_EQ(p.measured.position, m.position);
  EXPECT_EQ(p.measured.t_s, 3.5);
  ASSERT_EQ(p.positions.size(), 20u);
  ASSERT_EQ(p.headings.size(), 20u);
  for (std::size_t k = 0; k < 20; ++k) {
    const double s = 1.5 * 0.1 * static_cast<double>(k + 1);
    EXPECT_NEAR(p.positions[k].x(), 1.0 + s * std::cos(0.3), 1e-12) << k;
    EXPECT_NEAR(p.positions[k].y(), -2.0 + s * std::sin(0.3), 1e-12) << k;
    EXPECT_EQ(p.positions[k].z(), 0.15) << k;
    EXPECT_EQ(p.headings[k], 0.3) << k;
  }
  m.yaw_rate_rad_s = 0.5;  // R = v / ω = 3 m, centre to the left of the heading
  p = sensing.Step(35, m);
  const Vec3 centre = m.position + 3.0 * Vec3(-std::sin(0.3), std::cos(0.3), 0.0);
  for (std::size_t k = 0; k < 20; ++k) {
    EXPECT_NEAR((p.positions[k] - centre).norm(), 3.0, 1e-3) << k;
    EXPECT_NEAR(p.headings[k], 0.3 + 0.5 * 0.1 * static_cast<double>(k + 1), 1e-12) << k;
  }
  std::vector<Vec3> pos;
  std::vector<double> head;
  PredictTarget(m.position, m.heading_rad, m.speed_mps, m.yaw_rate_rad_s, 20, 0.1, &pos, &head);
  EXPECT_EQ(p.positions, pos);
  EXPECT_EQ(p.headings, head);
}

// A prediction of another horizon than the MPC's is refused (a sensing process started with other
// --set values than its drone's), naming both.
TEST_F(FlightSteps, APredictionOfAnotherHorizonIsRefused) {
  const TargetTruth truth(DriveLap(s_.target, s_.seed, 1000));
  DroneControl c(s_, s_.mpc, ScheduleOf(plan_, 0), truth.Position(0.0));
  MpcParams other = s_.mpc;
  other.horizon = s_.mpc.horizon + 1;
  try {
    (void)c.Step(0, TargetSensing(other).Step(0, truth.At(0.0)), {});
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("horizon is " + std::to_string(s_.mpc.horizon)), std::string::npos)
        << e.what();
  }
}

TEST(ShiftedTo, DropsThePointsThatArePastAndHoldsTheLast) {
  PeerPrediction p{1, 10, {Vec3(11, 0, 0), Vec3(12, 0, 0), Vec3(13, 0, 0), Vec3(14, 0, 0)}};
  const auto one = ShiftedTo(p, 11, 4);  // one step old: x_12.. x_14, x_14
  ASSERT_EQ(one.size(), 4u);
  EXPECT_EQ(one[0].x(), 12);
  EXPECT_EQ(one[2].x(), 14);
  EXPECT_EQ(one[3].x(), 14);
  const auto three = ShiftedTo(p, 13, 4);  // three steps old (two predictions lost)
  EXPECT_EQ(three[0].x(), 14);
  EXPECT_EQ(three[3].x(), 14);
  EXPECT_TRUE(ShiftedTo(PeerPrediction{}, 5, 4).empty());
}

TEST(PeerPredictions, UsesStepKMinusOneElseTheNewestOlderOneAndCountsTheMiss) {
  PeerPredictions p(1, 3);  // drone 1 of 3: peers 0 and 2
  EXPECT_TRUE(p.Complete(0));
  std::uint64_t late = 0;
  EXPECT_TRUE(p.For(0, &late).empty());
  EXPECT_EQ(late, 0u);
  const auto pred = [](int d, std::uint64_t k) {
    return PeerPrediction{d, k, {Vec3(static_cast<double>(k), d, 0), Vec3(static_cast<double>(k) + 1, d, 0)}};
  };
  p.Add(pred(0, 0));
  p.Add(pred(1, 0));            // its own: ignored
  EXPECT_FALSE(p.Complete(1));  // peer 2 not heard yet
  p.Add(pred(2, 0));
  EXPECT_TRUE(p.Complete(1));
  ASSERT_EQ(p.For(1, &late).size(), 2u);
  EXPECT_EQ(late, 0u);
  // Peer 0's predictions of steps 1 and 2 are lost, peer 2's of step 3 arrives early (before 4 starts).
  p.Add(pred(2, 1));
  p.Add(pred(2, 2));
  p.Add(pred(2, 3));
  EXPECT_FALSE(p.Complete(3));
  late = 0;
  const auto use = p.For(3, &late);
  ASSERT_EQ(use.size(), 2u);
  EXPECT_EQ(use[0].drone, 0);
  EXPECT_EQ(use[0].step, 0u);  // the newest before step 3: three steps old
  EXPECT_EQ(use[1].drone, 2);
  EXPECT_EQ(use[1].step, 2u);  // step 2's, not the early step 3's
  EXPECT_EQ(late, 1u);
  // Shifted by its age, the old one gives the points from step 4 on (its last point held).
  EXPECT_EQ(ShiftedTo(use[0], 3, 2)[0], Vec3(1, 0, 0));
}

TEST_F(FlightSteps, DroneControlByHandEqualsFlyTrial) {
  FlightParams fp;
  fp.mpc = s_.mpc;
  fp.duration_s = 3.0;
  TrialResult r;
  std::string why;
  auto flown_r = FlyTrial(s_, plan_, fp, 0, true);
  ASSERT_TRUE(test::Ok(flown_r));
  r = std::move(flown_r).value();
  const TargetTruth truth(DriveLap(s_.target, s_.seed, fp.trial_lap_offset));
  std::vector<DroneControl> c;
  c.reserve(2);
  const auto map = Roadmap::Build(s_.obstacles, RoadmapParamsOf(s_));
  ASSERT_TRUE(test::Ok(map));
  for (int d = 0; d < 2; ++d) {
    DroneSchedule sc = ScheduleOf(plan_, d);
    ASSERT_TRUE(test::Ok(PlanTransitions(**map, &sc)));
    c.emplace_back(s_, fp.mpc, sc, truth.Position(0.0));
  }
  std::vector<PeerPrediction> last(2);
  const std::uint64_t steps = 30;
  for (std::uint64_t k = 0; k < steps; ++k) {
    for (int d = 0; d < 2; ++d) {
      const auto& tr = r.trace[static_cast<std::size_t>(d)][k];
      EXPECT_EQ(tr.position, Vec3(c[static_cast<std::size_t>(d)].state()[0], c[static_cast<std::size_t>(d)].state()[1],
                                  c[static_cast<std::size_t>(d)].state()[2]))
          << "drone " << d << " step " << k;
    }
    std::vector<PeerPrediction> next(2);
    for (int d = 0; d < 2; ++d) {
      // Drone 0 as FlyTrial steps it; drone 1 the distributed way: its sensing's prediction through
      // the wire (what swarmtrack-videography-sensing sends its drone), which must not change a bit.
      const TargetState measured = truth.At(static_cast<double>(k) * fp.mpc.dt_s);
      DroneStepOutput o;
      if (d == 0) {
        o = c[0].Step(k, measured, last);
      } else {
        const auto encoded = EncodePrediction(d, TargetSensing(fp.mpc).Step(k, measured), false, k + 1);
        ASSERT_TRUE(test::Ok(encoded));
        const protocol::TargetPredictionPacket& p = *encoded;
        ASSERT_TRUE(protocol::IsValid(p, &why)) << why;
        bool stop = true;
        o = c[1].Step(k, DecodePrediction(p, &stop), last);
        EXPECT_FALSE(stop);
      }
      EXPECT_EQ(o.prediction.size(), static_cast<std::size_t>(fp.mpc.horizon));
      next[static_cast<std::size_t>(d)] = {d, k, o.prediction};
    }
    last = next;
  }
  EXPECT_EQ(r.solves, 2 * static_cast<int>(steps));
}

// The reference between shots is the PRM path: it starts at x̃ at the previous shot's end and ends
// at x̃ at the next one's start exactly, keeps the margin from every obstacle (checked densely with
// the exact distance) except on the straight legs out of an obstacle that x̃ touches, along which
// the distance only grows, and ModeAt runs along it in the time between the shots.
TEST_F(FlightSteps, TransitionsFollowTheRoadmapPathClearOfTheObstacles) {
  std::string why;
  const RoadmapParams rp = RoadmapParamsOf(s_);
  const auto map = Roadmap::Build(s_.obstacles, rp);
  ASSERT_TRUE(test::Ok(map));
  int transitions = 0;
  for (int d = 0; d < s_.drones; ++d) {
    DroneSchedule sc = ScheduleOf(plan_, d);
    ASSERT_TRUE(test::Ok(PlanTransitions(**map, &sc)));
    ASSERT_TRUE(sc.IsValid(s_.shots.size(), &why)) << why;
    EXPECT_TRUE(sc.shots.front().approach.empty());
    for (std::size_t i = 1; i < sc.shots.size(); ++i) {
      const ScheduledShot &p = sc.shots[i - 1], &l = sc.shots[i];
      const std::vector<Vec3>& a = l.approach;
      ASSERT_GE(a.size(), 2u);
      ++transitions;
      EXPECT_EQ(a.front(), ShotReferenceAt(sc, p, p.end_s));
      EXPECT_EQ(a.back(), ShotReferenceAt(sc, l, l.start_s));
      for (std::size_t j = 1; j < a.size(); ++j) {
        const bool first_leg_out = j == 1 && !(*map)->IsClear(a.front());
        const bool last_leg_in = j + 1 == a.size() && !(*map)->IsClear(a.back());
        double last = -1.0;
        for (int k = 0; k <= 400; ++k) {
          const double f = k / 400.0;
          const Vec3 q = first_leg_out ? a[0] + (a[1] - a[0]) * f : a[j - 1] + (a[j] - a[j - 1]) * f;
          double dist = std::numeric_limits<double>::infinity();
          for (const Ellipsoid& o : s_.obstacles) dist = std::min(dist, o.DistanceOutside(q));
          if (first_leg_out) {
            EXPECT_GE(dist, last - 1e-9) << "the way out only gains distance";
            last = dist;
          } else if (!last_leg_in) {
            EXPECT_GE(dist, rp.clearance_m - 1e-9) << "drone " << d << " transition " << i << " leg " << j;
          }
        }
      }
      // Between the shots the reference runs along the path: at the ends it is the path's ends.
      const ScheduleMode m0 = ModeAt(sc, p.end_s + 1e-9), m1 = ModeAt(sc, l.start_s - 1e-9);
      EXPECT_FALSE(m0.in_shot);
      EXPECT_LT((m0.reference - a.front()).norm(), 1e-6);
      EXPECT_LT((m1.reference - a.back()).norm(), 1e-6);
    }
  }
  EXPECT_GE(transitions, 2);
}

// The drones' processes plan their transitions from the decoded assignment; that must give the
// in-process schedules' paths bit for bit (the lockstep runs equal the in-process run).
TEST_F(FlightSteps, TransitionsFromTheWireEqualTheInProcessOnes) {
  const auto packet = EncodeAssignment(plan_, s_.drones, s_.shots.size(), 1);
  ASSERT_TRUE(test::Ok(packet));
  const auto schedules = DecodeAssignment(*packet, s_.drones, s_.shots.size());
  ASSERT_TRUE(test::Ok(schedules));
  const std::vector<DroneSchedule>& decoded = *schedules;
  const auto in_process = Roadmap::Build(s_.obstacles, RoadmapParamsOf(s_));
  const auto in_drone = Roadmap::Build(s_.obstacles, RoadmapParamsOf(s_));
  ASSERT_TRUE(test::Ok(in_process));
  ASSERT_TRUE(test::Ok(in_drone));
  for (int d = 0; d < s_.drones; ++d) {
    DroneSchedule a = ScheduleOf(plan_, d), b = decoded[static_cast<std::size_t>(d)];
    ASSERT_TRUE(test::Ok(PlanTransitions(**in_process, &a)));
    ASSERT_TRUE(test::Ok(PlanTransitions(**in_drone, &b)));
    ASSERT_EQ(a.shots.size(), b.shots.size());
    for (std::size_t i = 0; i < a.shots.size(); ++i) {
      ASSERT_EQ(a.shots[i].approach.size(), b.shots[i].approach.size()) << "drone " << d << " shot " << i;
      for (std::size_t j = 0; j < a.shots[i].approach.size(); ++j)
        EXPECT_EQ(a.shots[i].approach[j], b.shots[i].approach[j]) << "drone " << d << " shot " << i << " point " << j;
    }
  }
}

}  // namespace
}  // namespace swarmtrack::videography
