#include "swarmtrack/videography/assignment.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <CbcModel.hpp>
#include <OsiClpSolverInterface.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "swarmtrack/core/random.h"

namespace swarmtrack::videography {
namespace {

// A random instance: shots with random durations and sampled starts in [0, horizon], random costs and
// a random (deterministic, asymmetric) transition cost.
AssignmentProblem RandomProblem(std::uint64_t seed, std::size_t shots, std::size_t per_shot, int drones,
                                double horizon = 20.0) {
  Rng rng(seed);
  AssignmentProblem p;
  p.drones = drones;
  for (std::size_t j = 0; j < shots; ++j) {
    p.tau_s.push_back(rng.Uniform(2.0, 6.0));
    std::vector<Candidate> c;
    for (std::size_t a = 0; a < per_shot; ++a)
      c.push_back({std::round(rng.Uniform(0.0, horizon) * 2) / 2, rng.Uniform(0, 5)});
    p.candidates.push_back(c);
  }
  const std::uint64_t tseed = Mix64(seed);
  p.transition = [tseed](std::size_t j, std::size_t a, std::size_t k, std::size_t b) {
    Rng t(DeriveSeed(tseed, {j, a, k, b}));
    return t.Uniform(0.0, 3.0);
  };
  return p;
}

TEST(Assignment, IlpEqualsExhaustiveEnumeration) {
  int feasible = 0, infeasible = 0;
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    const std::size_t shots = 3 + seed % 3;             // 3..5
    const std::size_t per_shot = 2 + seed % 2;          // 2..3
    const int drones = 1 + static_cast<int>(seed % 3);  // 1..3
    const double horizon = seed % 4 == 0 ? 6.0 : 20.0;  // a crowded window: often infeasible
    const AssignmentProblem p = RandomProblem(seed, shots, per_shot, drones, horizon);
    const AssignmentResult ilp = SolveIlp(p);
    const AssignmentResult ref = SolveExhaustive(p);
    ASSERT_EQ(ToString(ilp.status), std::string(ToString(ref.status))) << "seed " << seed;
    if (ref.status == AssignmentStatus::kOptimal) {
      ++feasible;
      EXPECT_NEAR(ilp.objective, ref.objective, 1e-6) << "seed " << seed;
      std::string why;
      EXPECT_TRUE(CheckAssignment(p, ilp.assignment, &why)) << "seed " << seed << ": " << why;
      EXPECT_NEAR(AssignmentCost(p, ilp.assignment), ilp.objective, 1e-9) << "seed " << seed;
      EXPECT_LE(ilp.best_bound, ilp.objective + 1e-9) << "seed " << seed;
      // The greedy baseline is valid when it succeeds and never beats the optimum.
      const AssignmentResult g = SolveGreedy(p);
      if (g.status == AssignmentStatus::kOptimal) {
        EXPECT_TRUE(CheckAssignment(p, g.assignment, &why)) << "seed " << seed << ": " << why;
        EXPECT_GE(g.objective, ilp.objective - 1e-9) << "seed " << seed;
      }
    } else {
      ++infeasible;
      EXPECT_FALSE(ilp.diagnosis.empty()) << "seed " << seed;
    }
  }
  EXPECT_GT(feasible, 20);
  EXPECT_GT(infeasible, 3);
}

// Properties on larger instances, where enumeration is out of reach: every solution is a valid
// assignment (each shot once, sampled starts, per drone time-ordered with (3e)) whose recomputed
// cost is the objective, and no cheaper than the greedy baseline's.
TEST(Assignment, IlpSolutionsAreTimeOrderedAndComplete) {
  for (std::uint64_t seed = 100; seed < 115; ++seed) {
    const AssignmentProblem p = RandomProblem(seed, 9, 6, 3, 60.0);
    const AssignmentResult r = SolveIlp(p);
    if (r.status != AssignmentStatus::kOptimal) {
      EXPECT_EQ(r.status, AssignmentStatus::kInfeasible) << "seed " << seed;
      continue;
    }
    std::string why;
    ASSERT_TRUE(CheckAssignment(p, r.assignment, &why)) << "seed " << seed << ": " << why;
    ASSERT_EQ(r.assignment.size(), 9u);
    for (std::size_t i = 1; i < r.assignment.size(); ++i) {
      const AssignedShot &a = r.assignment[i - 1], &b = r.assignment[i];
      if (a.drone == b.drone) {
        EXPECT_GE(b.start_s, a.end_s - 1e-9) << "seed " << seed;
      }
    }
    EXPECT_NEAR(AssignmentCost(p, r.assignment), r.objective, 1e-9);
    const AssignmentResult g = SolveGreedy(p);
    if (g.status == AssignmentStatus::kOptimal) {
      EXPECT_GE(g.objective, r.objective - 1e-9) << "seed " << seed;
    }
  }
}

// A time limit far too short for the instance: whatever CBC reached, the report is consistent (a
// time-limited solution is a valid assignment whose bound does not exceed its cost). Which status is
// reached depends on the host's speed, so each is checked on its own terms.
TEST(Assignment, TimeLimitReportsBoundAndValidIncumbent) {
  const AssignmentProblem p = RandomProblem(11, 15, 8, 3, 90.0);
  IlpOptions o;
  o.time_limit_s = 1e-3;
  const AssignmentResult r = SolveIlp(p, o);
  std::cout << "status " << ToString(r.status) << " after " << r.solve_time_s << " s\n";
  std::string why;
  switch (r.status) {
    case AssignmentStatus::kTimeLimit:
    case AssignmentStatus::kOptimal:
      EXPECT_TRUE(CheckAssignment(p, r.assignment, &why)) << why;
      EXPECT_LE(r.best_bound, r.objective + 1e-9);
      break;
    case AssignmentStatus::kTimeLimitNoSolution:
      EXPECT_TRUE(r.assignment.empty());
      break;
    default:
      ADD_FAILURE() << "unexpected status " << ToString(r.status) << ": " << r.diagnosis;
  }
}

TEST(Assignment, OverlappingShotsNeedTwoDrones) {
  AssignmentProblem p;
  p.drones = 1;
  p.tau_s = {5, 5, 4};
  p.candidates = {{{0, 1}, {1, 2}}, {{20, 1}}, {{22, 1}, {23, 0.5}}};  // shots 2 and 3 overlap
  p.transition = [](std::size_t, std::size_t, std::size_t, std::size_t) { return 0.1; };
  AssignmentResult r = SolveIlp(p);
  ASSERT_EQ(r.status, AssignmentStatus::kInfeasible);
  EXPECT_NE(r.diagnosis.find("shots 2 and 3 overlap"), std::string::npos) << r.diagnosis;
  EXPECT_NE(r.diagnosis.find("only 1 drone is free"), std::string::npos) << r.diagnosis;
  p.drones = 2;
  r = SolveIlp(p);
  ASSERT_EQ(r.status, AssignmentStatus::kOptimal) << r.diagnosis;
  // Shot 1 at 0 (cost 1), shot 2 at 20 (1) after it (+0.1), shot 3 at 23 (0.5) on the other drone.
  EXPECT_NEAR(r.objective, 2.6, 1e-9);
  // A shot with no sampled start.
  p.candidates[0].clear();
  r = SolveIlp(p);
  ASSERT_EQ(r.status, AssignmentStatus::kInfeasible);
  EXPECT_NE(r.diagnosis.find("shot 1 has no sampled start"), std::string::npos) << r.diagnosis;
  // Invalid input is named.
  p.drones = 0;
  r = SolveIlp(p);
  EXPECT_EQ(r.status, AssignmentStatus::kInvalidInput);
  EXPECT_EQ(r.diagnosis.rfind("drones", 0), 0u) << r.diagnosis;
}

// The LP file is a complete instance: read back by CBC's LP reader and solved again it gives the
// same optimum, and its rows are named after the constraint families.
TEST(Assignment, LpExportRoundTrips) {
  const AssignmentProblem p = RandomProblem(7, 5, 4, 2, 30.0);
  const std::string path =
      (std::filesystem::temp_directory_path() / ("videography_lp_" + std::to_string(::getpid()) + ".lp")).string();
  IlpOptions o;
  o.lp_path = path;
  const AssignmentResult r = SolveIlp(p, o);
  ASSERT_EQ(r.status, AssignmentStatus::kOptimal) << r.diagnosis;
  std::ifstream in(path);
  ASSERT_TRUE(in.good()) << path;
  std::stringstream text;
  text << in.rdbuf();
  for (const char* s : {"c6c_shot1", "c6d_s1t0", "c6e_d1", "x_d1_s1t0"}) {
    EXPECT_NE(text.str().find(s), std::string::npos) << s;
  }
  OsiClpSolverInterface solver;
  solver.messageHandler()->setLogLevel(0);
  ASSERT_EQ(solver.readLp(path.c_str()), 0);
  EXPECT_EQ(solver.getNumCols(), r.variables);
  EXPECT_EQ(solver.getNumRows(), r.constraints);
  CbcModel model(solver);
  model.setLogLevel(0);
  model.branchAndBound();
  ASSERT_TRUE(model.isProvenOptimal());
  EXPECT_NEAR(model.getObjValue(), r.objective, 1e-6);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace swarmtrack::videography
