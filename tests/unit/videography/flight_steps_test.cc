// The flight's step classes (flight_steps.h): what the in-process flight and the distributed
// services share. The schedule's reference window gives exactly what the full x̃ gives, a peer's
// prediction is shifted by its age, a schedule that does not cover its shot is rejected, and
// DroneControl stepped by hand with one-step-late predictions reproduces FlyTrial exactly.

#include "swarmtrack/videography/flight_steps.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>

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
    std::vector<std::string> errors;
    ASSERT_TRUE(LoadVideographyScenario(Scenario("overlap-team.toml"), {"mpc.max_iterations=3"}, &s_, &errors))
        << (errors.empty() ? "" : errors.front());
    std::string why;
    ASSERT_TRUE(PlanShots(s_, IlpOptions{}, &plan_, &why)) << why;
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
  ASSERT_TRUE(FlyTrial(s_, plan_, fp, 0, true, &r, &why)) << why;
  const TargetTruth truth(DriveLap(s_.target, s_.seed, fp.trial_lap_offset));
  std::vector<DroneControl> c;
  c.reserve(2);
  const auto map = Roadmap::Build(s_.obstacles, RoadmapParamsOf(s_), &why);
  ASSERT_NE(map, nullptr) << why;
  for (int d = 0; d < 2; ++d) {
    DroneSchedule sc = ScheduleOf(plan_, d);
    ASSERT_TRUE(PlanTransitions(*map, &sc, &why)) << why;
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
      const DroneStepOutput o =
          c[static_cast<std::size_t>(d)].Step(k, truth.At(static_cast<double>(k) * fp.mpc.dt_s), last);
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
  const auto map = Roadmap::Build(s_.obstacles, rp, &why);
  ASSERT_NE(map, nullptr) << why;
  int transitions = 0;
  for (int d = 0; d < s_.drones; ++d) {
    DroneSchedule sc = ScheduleOf(plan_, d);
    ASSERT_TRUE(PlanTransitions(*map, &sc, &why)) << why;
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
        const bool first_leg_out = j == 1 && !map->IsClear(a.front());
        const bool last_leg_in = j + 1 == a.size() && !map->IsClear(a.back());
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
  std::string why;
  protocol::ShotAssignmentPacket packet;
  ASSERT_TRUE(EncodeAssignment(plan_, s_.drones, s_.shots.size(), 1, &packet, &why)) << why;
  std::vector<DroneSchedule> decoded;
  ASSERT_TRUE(DecodeAssignment(packet, s_.drones, s_.shots.size(), &decoded, &why)) << why;
  const auto in_process = Roadmap::Build(s_.obstacles, RoadmapParamsOf(s_), &why);
  const auto in_drone = Roadmap::Build(s_.obstacles, RoadmapParamsOf(s_), &why);
  ASSERT_NE(in_process, nullptr) << why;
  ASSERT_NE(in_drone, nullptr) << why;
  for (int d = 0; d < s_.drones; ++d) {
    DroneSchedule a = ScheduleOf(plan_, d), b = decoded[static_cast<std::size_t>(d)];
    ASSERT_TRUE(PlanTransitions(*in_process, &a, &why)) << why;
    ASSERT_TRUE(PlanTransitions(*in_drone, &b, &why)) << why;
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
