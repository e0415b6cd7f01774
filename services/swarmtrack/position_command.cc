// `swarmtrack position`: one-shot optimal positioning of a multi-camera agent over static targets
// (Vargas et al. 2022, "flying chameleons"). The geometry lives in swarmtrack::chameleon; this
// file only parses, validates and prints.
//
// The chameleon headers are only on the include path when the executable links
// swarmtrack::chameleon; until then this command reports that it is not built, so that the rest
// of the tool keeps compiling.

#include <iostream>

#include "commands.h"

#if __has_include(<swarmtrack/chameleon/positioning.h>)

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "swarmtrack/chameleon/parse.h"
#include "swarmtrack/chameleon/positioning.h"

namespace swarmtrack::cli {

namespace {

constexpr int kExitBadInput = 2;

int Fail(const std::string& what) {
  std::cerr << "swarmtrack position: " << what << "\n";
  return kExitBadInput;
}

}  // namespace

int RunPosition(int argc, char** argv) {
  namespace ch = swarmtrack::chameleon;
  CLI::App app{"Optimal position of one multi-camera UAV over a set of targets (flying chameleons)",
               "position"};
  std::string strategy_text, targets_text, focal_text, weights_text;
  double h_min = kNaN, h_max = kNaN, gamma_lim_deg = 70.0, r_lim = kNaN;
  bool json = false;
  app.add_option("--strategy", strategy_text,
                 "naive-uniform | naive-hull | analytic | opt-uniform | opt-minmax")->required();
  app.add_option("--targets", targets_text, "target positions \"x,y,z;x,y,z;...\" [m]")->required();
  app.add_option("--focal-mm", focal_text, "focal length per target's camera \"f1,f2,...\" [mm]")->required();
  app.add_option("--hmin", h_min, "minimum altitude [m]")->required();
  app.add_option("--hmax", h_max, "maximum altitude [m]")->required();
  app.add_option("--gamma-lim-deg", gamma_lim_deg, "admissible verticality limit [deg] (default 70)");
  app.add_option("--r-lim", r_lim, "admissible projection ratio r_lim (default r_max/30, r_max = f_max/h_min)");
  app.add_option("--weights", weights_text, "per-target weights eps_i \"w1,w2,...\" (default all 1)");
  app.add_flag("--json", json, "print one JSON object instead of a table");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }

  ch::Strategy strategy{};
  if (!ch::ParseStrategy(strategy_text, &strategy))
    return Fail("--strategy: unknown strategy '" + strategy_text +
                "' (expected naive-uniform, naive-hull, analytic, opt-uniform or opt-minmax)");
  ch::PositioningProblem pb;
  auto parsed_targets = ch::ParseTargets(targets_text);
  if (!parsed_targets) return Fail("--targets: " + parsed_targets.error().message);
  pb.targets = std::move(parsed_targets).value();
  auto focal_mm = ch::ParseDoubleList(focal_text);
  if (!focal_mm) return Fail("--focal-mm: " + focal_mm.error().message);
  for (double f : focal_mm.value()) pb.focal_m.push_back(f * 1e-3);  // the index wants metres (f = 0.05)
  if (!weights_text.empty()) {
    auto weights = ch::ParseDoubleList(weights_text);
    if (!weights) return Fail("--weights: " + weights.error().message);
    pb.weights = std::move(weights).value();
  }
  if (!std::isfinite(gamma_lim_deg)) return Fail("--gamma-lim-deg must be finite");
  pb.h_min = h_min;
  pb.h_max = h_max;
  pb.gamma_lim_rad = DegToRad(gamma_lim_deg);
  pb.r_lim = r_lim;
  std::string why;
  if (!pb.IsValid(&why)) return Fail(why);

  const auto t0 = CliClock().Now();
  const ch::PositioningResult res = ch::SolvePositioning(pb, strategy);
  const auto t1 = CliClock().Now();
  const double solve_us = std::chrono::duration<double, std::micro>(t1 - t0).count();
  if (res.status != ch::ErrorCode::kOk && res.status != ch::ErrorCode::kNotConverged) {
    std::cerr << "swarmtrack position: solver failed (" << ch::StatusName(res.status) << "): "
              << res.message << "\n";
    return 1;
  }
  const auto metrics = ch::EvaluateTargets(pb, res.position);
  const auto summary = ch::Summarise(metrics);

  if (json) {
    nlohmann::json j;
    j["strategy"] = std::string(ch::StrategyName(strategy));
    j["status"] = std::string(ch::StatusName(res.status));
    j["position"] = {res.position.x(), res.position.y(), res.position.z()};
    j["index"] = res.index;
    j["uniform_index"] = ch::UniformIndex(pb, res.position);
    j["minmax_index"] = ch::MinMaxIndex(pb, res.position);
    j["solve_time_us"] = solve_us;
    j["iterations"] = res.iterations;
    j["h_min"] = pb.h_min;
    j["h_max"] = pb.h_max;
    j["gamma_lim_deg"] = gamma_lim_deg;
    j["r_lim"] = pb.RLim();
    nlohmann::json targets = nlohmann::json::array();
    for (std::size_t i = 0; i < pb.size(); ++i) {
      targets.push_back({{"index", i},
                         {"position", {pb.targets[i].x(), pb.targets[i].y(), pb.targets[i].z()}},
                         {"focal_mm", pb.focal_m[i] * 1e3},
                         {"weight", pb.Weight(i)},
                         {"distance_m", metrics[i].distance_m},
                         {"optical_range", metrics[i].optical_range},
                         {"verticality_deg", RadToDeg(metrics[i].verticality_rad)},
                         {"j", metrics[i].j}});
    }
    j["targets"] = targets;
    j["summary"] = {{"mean_optical_range", summary.mean_optical_range},
                    {"max_optical_range", summary.max_optical_range},
                    {"mean_verticality_deg", RadToDeg(summary.mean_verticality_rad)},
                    {"max_verticality_deg", RadToDeg(summary.max_verticality_rad)},
                    {"mean_j", summary.mean_j},
                    {"max_j", summary.max_j}};
    std::cout << j.dump(2) << "\n";
    return 0;
  }

  std::ostringstream out;
  out << std::fixed;
  out << "strategy   " << ch::StrategyName(strategy) << " (" << ch::StatusName(res.status) << ")\n";
  out << std::setprecision(3) << "position   [" << res.position.x() << ", " << res.position.y() << ", "
      << res.position.z() << "] m\n";
  out << std::setprecision(6) << "index      " << res.index
      << (strategy == ch::Strategy::kOptMinMax ? "  (max_i J_i)" : "  (sum_i J_i)") << "\n";
  out << std::setprecision(1) << "solve time " << solve_us << " us\n";
  out << std::setprecision(3) << "r_lim " << std::scientific << pb.RLim() << std::fixed
      << ", gamma_lim " << gamma_lim_deg << " deg, h in [" << pb.h_min << ", " << pb.h_max << "] m\n\n";
  out << "  i        x        y        z   f[mm]    d[m]        d/f  gamma[deg]         J_i\n";
  for (std::size_t i = 0; i < pb.size(); ++i) {
    out << std::setw(3) << i << std::setprecision(2) << std::setw(9) << pb.targets[i].x() << std::setw(9)
        << pb.targets[i].y() << std::setw(9) << pb.targets[i].z() << std::setprecision(1) << std::setw(8)
        << pb.focal_m[i] * 1e3 << std::setprecision(2) << std::setw(8) << metrics[i].distance_m
        << std::setprecision(1) << std::setw(11) << metrics[i].optical_range << std::setprecision(2)
        << std::setw(12) << RadToDeg(metrics[i].verticality_rad) << std::setprecision(6) << std::setw(12)
        << metrics[i].j << "\n";
  }
  out << std::setprecision(1) << " mean" << std::setw(43) << summary.mean_optical_range
      << std::setprecision(2) << std::setw(12) << RadToDeg(summary.mean_verticality_rad)
      << std::setprecision(6) << std::setw(12) << summary.mean_j << "\n";
  out << std::setprecision(1) << "  max" << std::setw(43) << summary.max_optical_range
      << std::setprecision(2) << std::setw(12) << RadToDeg(summary.max_verticality_rad)
      << std::setprecision(6) << std::setw(12) << summary.max_j << "\n";
  std::cout << out.str();
  return 0;
}

}  // namespace swarmtrack::cli

#else  // chameleon library not linked

namespace swarmtrack::cli {
int RunPosition(int /*argc*/, char** /*argv*/) {
  std::cerr << "swarmtrack position: not built (link swarmtrack::chameleon)\n";
  return 2;
}
}  // namespace swarmtrack::cli

#endif
