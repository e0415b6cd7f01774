// Lockstep `swarmtrack launch` gives the same per-step estimates as sim::Simulation in-process
// (same scenario, same seed) within 1e-6 m, on Fast DDS, Cyclone DDS and mixed.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "swarmtrack/scenario/scenario.h"
#include "swarmtrack/sim/metrics.h"
#include "swarmtrack/sim/simulation.h"
#include "swarmtrack/test_support/result.h"
#include "swarmtrack/test_support/support.h"

namespace swarmtrack {
namespace {

using test::Env;

const std::vector<std::string> kSets{"vehicles=5", "duration_s=5", "metrics.steady_after_s=2"};

/// `extra`: more --set overrides for both; `min_valid`: the fraction of estimates that must be valid.
void CheckEquivalence(const std::string& dds, int domain, const std::vector<std::string>& extra = {},
                      double min_valid = 0.5) {
  std::vector<std::string> sets = kSets;
  sets.insert(sets.end(), extra.begin(), extra.end());
  const std::string src = Env("SWARMTRACK_SOURCE_DIR");
  const std::string bin = Env("SWARMTRACK_BIN_DIR");
  ASSERT_FALSE(src.empty());
  ASSERT_FALSE(bin.empty());
  const std::string scenario_path = src + "/scenarios/paper/tracking-eight.toml";
  const std::string run_dir = "/tmp/swarmtrack-equivalence-" + dds + "-" + std::to_string(::getpid());
  std::string cmd = bin + "/swarmtrack launch " + scenario_path + " --quiet --dds " + dds + " --domain " +
                    std::to_string(domain) + " --run-dir " + run_dir + " --json " + run_dir + "/report.json";
  for (const auto& s : sets) cmd += " --set " + s;
  cmd += " > " + run_dir + ".out 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd << "\n(see " << run_dir << ".out and " << run_dir << "/*.log)";

  const auto loaded = scenario::LoadScenarioWithSets(scenario_path, sets);
  ASSERT_TRUE(test::Ok(loaded));
  const scenario::Scenario& sc = *loaded;
  sim::Simulation reference(sc, sim::RunSeed(sc.seed, 0), true);
  reference.RunToEnd();
  const auto& trace = reference.trace();

  std::ifstream in(run_dir + "/estimates.csv");
  ASSERT_TRUE(in.good());
  std::string line;
  std::getline(in, line);  // header
  double max_diff = 0.0;
  std::size_t rows = 0;
  std::size_t valid = 0;
  while (std::getline(in, line)) {
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ls(line);
    std::size_t k = 0;
    std::size_t i = 0;
    int v = 0;
    std::string xs;
    std::string ys;
    ls >> k >> i >> v >> xs >> ys;
    ASSERT_LT(k, trace.estimate.size());
    ASSERT_LT(i, trace.estimate[k].size());
    const Vec2& ref = trace.estimate[k][i];
    ++rows;
    if (v == 0) {
      EXPECT_FALSE(ref.allFinite()) << "step " << k << " vehicle " << i << ": reference has an estimate";
      continue;
    }
    ++valid;
    ASSERT_TRUE(ref.allFinite()) << "step " << k << " vehicle " << i << ": reference has no estimate";
    const double d = (Vec2(std::stod(xs), std::stod(ys)) - ref).norm();
    max_diff = std::max(max_diff, d);
    EXPECT_LE(d, 1e-6) << "step " << k << " vehicle " << i;
  }
  EXPECT_EQ(rows, trace.estimate.size() * static_cast<std::size_t>(sc.vehicles));
  EXPECT_GT(static_cast<double>(valid), min_valid * static_cast<double>(rows));
  std::ifstream report_file(run_dir + "/report.json");
  const nlohmann::json report = nlohmann::json::parse(report_file, nullptr, false);
  if (sc.radio.has_delay()) {
    // The same packets late in the readers as in sim::Radio (radio::HopSchedule on both sides), but
    // for the last step's consensus packets from senders beyond range: no round waits for those, so
    // an estimator may exit before they arrive (seen: 2 of 6000).
    ASSERT_TRUE(report.is_object() && report["radio"].contains("late")) << "the launch report counts late packets";
    const auto late = report["radio"]["late"].get<std::uint64_t>();
    const std::uint64_t last_step =
        static_cast<std::uint64_t>(estimation::RoundsPerStep(sc.estimator) * sc.vehicles * (sc.vehicles - 1));
    EXPECT_LE(late, reference.radio().Totals().late) << "consensus";
    EXPECT_GE(late + last_step, reference.radio().Totals().late) << "consensus";
    EXPECT_EQ(report["radio"]["late_states"].get<std::uint64_t>(), reference.radio().Totals().late_states) << "states";
  }
  const double rmse = report.is_object() && report["rmse_m"].is_number() ? report["rmse_m"].get<double>() : kNaN;
  std::cout << dds << ": " << rows << " estimates compared, max difference " << max_diff << " m (launch RMSE " << rmse
            << " m, simulate " << sim::ComputeRunMetrics(sc, reference.errors()).rmse_m << " m)\n";
}

TEST(ServicesEquivalence, FastDds) { CheckEquivalence("fastdds", 171); }
TEST(ServicesEquivalence, CycloneDds) { CheckEquivalence("cyclonedds", 172); }
// Odd vehicles (index 0, 2, 4) on Fast DDS, even ones and the world's peers mixed. Used to abort in
// Fast DDS 2.9.1's statistics code (OutputTrafficManager.hpp:87: no output channel for a locator)
// because Cyclone announced multicast locators; the Cyclone config is unicast-only now.
TEST(ServicesEquivalence, Mixed) { CheckEquivalence("mixed", 173); }

// A radio delay on the lockstep run clock, each hop of a step at its own run time (radio::HopSchedule,
// QOS.md "Radio emulation"; h = 0.5 dt / 4 = 6.25 ms): 20 ms > h, so every state is heard one step
// late and no consensus packet makes its round, in the services as in sim::Radio.
TEST(ServicesEquivalence, CycloneDdsWithRadioDelay) {
  CheckEquivalence("cyclonedds", 174, {"radio.delay_s=0.02"}, 0.0);
}
// A delay of U[4, 9) ms straddles h: some packets make their round, others are late (and hold their
// sender's next ones, first in first out), the same ones in the services' readers as in sim::Radio.
TEST(ServicesEquivalence, CycloneDdsWithRadioDelayAcrossAHop) {
  CheckEquivalence("cyclonedds", 178, {"radio.delay_s=0.004", "radio.delay_jitter_s=0.005"}, 0.0);
}

}  // namespace
}  // namespace swarmtrack
