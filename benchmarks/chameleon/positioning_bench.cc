// Solve time per strategy for 4, 8 and 16 targets, cold (default start) and warm (previous
// step's optimum after the targets moved ~0.5 m), with optimality checked against the dense
// brute-force reference on the same instances.
//
//   chameleon_bench [--json FILE] [google-benchmark flags]
// Prints a table and one JSON object (stdout, and FILE if given), then runs the Google
// Benchmark cases.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "swarmtrack/chameleon/positioning.h"
#include "swarmtrack/core/random.h"

namespace ch = swarmtrack::chameleon;
using swarmtrack::Rng;
using swarmtrack::Vec3;

namespace {

constexpr std::uint64_t kSeed = 20220318;  // paper publication date
constexpr int kInstances = 5;

struct Instance {
  ch::PositioningProblem problem;  // step k
  ch::PositioningProblem moved;    // step k + 1: every target moved by <= 0.5 m
};

Instance MakeInstance(std::size_t n, int index) {
  Rng rng(swarmtrack::DeriveSeed(kSeed, {n, static_cast<std::uint64_t>(index)}));
  Instance in;
  auto& pb = in.problem;
  for (std::size_t i = 0; i < n; ++i) {
    pb.targets.emplace_back(rng.Uniform(-80, 80), rng.Uniform(-80, 80), 0.0);
    pb.focal_m.push_back(rng.Bernoulli(0.25) ? 0.02 : 0.05);
  }
  pb.h_min = 10;
  pb.h_max = 150;
  pb.r_lim = 1.66e-4;
  in.moved = pb;
  for (auto& t : in.moved.targets) t += Vec3(rng.Uniform(-0.35, 0.35), rng.Uniform(-0.35, 0.35), 0.0);
  return in;
}

const ch::Strategy kStrategies[] = {ch::Strategy::kNaiveUniform, ch::Strategy::kNaiveConvexHull,
                                    ch::Strategy::kAnalytic, ch::Strategy::kOptUniform,
                                    ch::Strategy::kOptMinMax};

double TimeMedianUs(const ch::PositioningProblem& pb, ch::Strategy s, const ch::SolveOptions& o, int reps) {
  std::vector<double> t;
  t.reserve(static_cast<std::size_t>(reps));
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    auto res = ch::SolvePositioning(pb, s, o);
    benchmark::DoNotOptimize(res);
    const auto t1 = std::chrono::steady_clock::now();
    t.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  std::nth_element(t.begin(), t.begin() + reps / 2, t.end());
  return t[static_cast<std::size_t>(reps / 2)];
}

nlohmann::json RunReport() {
  nlohmann::json rows = nlohmann::json::array();
  std::cout << "strategy       n  start  median_us(worst inst)  max_rel_gap_vs_bruteforce  ok\n";
  for (std::size_t n : {4u, 8u, 16u}) {
    std::vector<Instance> inst;
    std::vector<Vec3> ref_u, ref_m;
    for (int k = 0; k < kInstances; ++k) {
      inst.push_back(MakeInstance(n, k));
      ref_u.push_back(ch::BruteForceMinimum(inst.back().moved, false));
      ref_m.push_back(ch::BruteForceMinimum(inst.back().moved, true));
    }
    for (ch::Strategy s : kStrategies) {
      for (bool warm : {false, true}) {
        const bool iterative = s == ch::Strategy::kOptUniform || s == ch::Strategy::kOptMinMax;
        if (warm && !iterative) continue;
        double worst_median = 0, max_gap = 0;
        bool ok = true;
        for (int k = 0; k < kInstances; ++k) {
          const auto& in = inst[static_cast<std::size_t>(k)];
          ch::SolveOptions o;
          if (warm) o.initial_guess = ch::SolvePositioning(in.problem, s).position;
          const auto res = ch::SolvePositioning(in.moved, s, o);
          ok = ok && res.status == ch::ErrorCode::kOk;
          worst_median = std::max(worst_median, TimeMedianUs(in.moved, s, o, 401));
          if (iterative) {
            const bool mm = s == ch::Strategy::kOptMinMax;
            const double ref = mm ? ch::MinMaxIndex(in.moved, ref_m[static_cast<std::size_t>(k)])
                                  : ch::UniformIndex(in.moved, ref_u[static_cast<std::size_t>(k)]);
            // Signed: positive = worse than the brute force reference.
            const double gap = (res.index - ref) / ref;
            max_gap = std::max(max_gap, gap);
            ok = ok && gap <= 1e-6;
          }
        }
        std::cout << std::left << std::setw(14) << ch::StrategyName(s) << std::right << std::setw(3) << n
                  << std::setw(7) << (warm ? "warm" : "cold") << std::setw(16) << std::fixed << std::setprecision(1)
                  << worst_median << std::setw(26) << std::scientific << std::setprecision(2)
                  << (iterative ? max_gap : 0.0) << std::setw(10) << (ok ? "yes" : "NO") << "\n";
        rows.push_back({{"strategy", std::string(ch::StrategyName(s))},
                        {"targets", n},
                        {"start", warm ? "warm" : "cold"},
                        {"median_us_worst_instance", worst_median},
                        {"max_rel_gap_vs_bruteforce", iterative ? max_gap : 0.0},
                        {"optimal_within_1e-6", ok}});
      }
    }
  }
  return {{"seed", kSeed}, {"instances_per_size", kInstances}, {"results", rows}};
}

void BM_Solve(benchmark::State& state) {
  const auto s = static_cast<ch::Strategy>(state.range(0));
  const auto n = static_cast<std::size_t>(state.range(1));
  const bool warm = state.range(2) != 0;
  const Instance in = MakeInstance(n, 0);
  ch::SolveOptions o;
  if (warm) o.initial_guess = ch::SolvePositioning(in.problem, s).position;
  for (auto _ : state) {
    auto r = ch::SolvePositioning(in.moved, s, o);
    benchmark::DoNotOptimize(r);
  }
  state.SetLabel(std::string(ch::StrategyName(s)) + (warm ? "/warm" : "/cold"));
}

void Args(benchmark::internal::Benchmark* b) {
  for (int s = 0; s < 5; ++s)
    for (int n : {4, 8, 16})
      for (int w : {0, 1})
        if (w == 0 || s >= 3) b->Args({s, n, w});
}
BENCHMARK(BM_Solve)->Apply(Args)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  std::string json_path;
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--json") == 0 && i + 1 < argc) {
      json_path = argv[++i];
    } else {
      rest.push_back(argv[i]);
    }
  }
  for (const char* a : rest) {
    if (std::strcmp(a, "--help") == 0 || std::strcmp(a, "-h") == 0) {
      std::cout << "usage: chameleon_bench [--json FILE] [Google Benchmark options]\n"
                   "Solve times of the positioning strategies (a JSON report, then the micro-benchmarks).\n\n";
    }
  }
  // Before any work: --help exits here (0), an unknown option is an error (2).
  int rc = static_cast<int>(rest.size());
  benchmark::Initialize(&rc, rest.data());
  if (benchmark::ReportUnrecognizedArguments(rc, rest.data())) return 2;
  const nlohmann::json report = RunReport();
  std::cout << report.dump() << "\n";
  if (!json_path.empty()) std::ofstream(json_path) << report.dump(2) << "\n";
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
