#include "common.h"

#include <CLI/CLI.hpp>
#include <iostream>

namespace swarmtrack::service::videography {

std::optional<int> Parse(int argc, char** argv, const std::string& name, const std::string& role, ServiceArgs* args,
                         VideographyOptions* opt, vg::VideographyScenario* sc) {
  const auto rc = ParseArgs(argc, argv, name, role == "drone" || role == "sensing", args, [&](CLI::App& cli) {
    auto* app = &cli;
    app->add_option("--seed", opt->seed, "the scenario's seed (warm-up and trial laps), as simulate --seed")
        ->check(CLI::Range(0LL, 2147483647LL));
    if (role == "world") {
      app->add_option("--duration", opt->duration_s, "fly only the lap's first S seconds (default: the whole lap)")
          ->check(CLI::Range(0.0, 1e6));
      app->add_option("--trial", opt->trial, "trial lap the car drives (0-based: simulate's run K+1)")
          ->check(CLI::Range(0, 1000000));
      app->add_option("--json", opt->json, "write the report (as simulate --json) to FILE");
      app->add_option("--trace", opt->trace, "write every step's drone positions and viewpoints (CSV) to FILE");
      app->add_option("--result", opt->result,
                      "write the trial's result (every field a report over trials needs, %.17g) to FILE, for "
                      "swarmtrack launch --runs");
      app->add_flag("--recorder", opt->recorder,
                    "wait for `swarmtrack record` (launch --record) at start-up and for its acknowledgement of every "
                    "step, so it records every sample");
    }
  });
  if (rc) return rc;
  std::vector<std::string> sets = args->sets;
  if (opt->seed >= 0) sets.push_back("seed=" + std::to_string(opt->seed));
  auto loaded = vg::LoadVideographyScenario(args->scenario_path, sets);
  if (!loaded) {
    for (const auto& e : loaded.error().Lines()) std::cerr << name << ": " << e << "\n";
    return 2;
  }
  *sc = std::move(loaded).value();
  if ((role == "drone" || role == "sensing") && args->vehicle >= sc->drones) {
    std::cerr << name << ": --vehicle " << args->vehicle << ": the scenario has " << sc->drones << " drones\n";
    return 2;
  }
  if (args->vehicle < -1) {
    std::cerr << name << ": --vehicle: expected >= 0\n";
    return 2;
  }
  return std::nullopt;
}

int Main(int argc, char** argv, const std::string& name, const std::string& role, const Body& body) {
  ServiceArgs args;
  VideographyOptions opt;
  vg::VideographyScenario sc;
  if (const auto rc = Parse(argc, argv, name, role, &args, &opt, &sc)) return *rc;
  InstallStopHandler();
  return body(args, opt, sc);
}

int Main(int argc, char** argv, const std::string& name, const std::string& role, const ConnectedBody& body) {
  return Main(argc, argv, name, role,
              Body([&](const ServiceArgs& args, const VideographyOptions& opt, const vg::VideographyScenario& sc) {
                auto t = MakeTransport(name, args);
                if (!t) return 1;
                // The transport's teardown (the body's endpoints are gone by then).
                return BoundTeardown(name, body(args, opt, sc, *t));
              }));
}

transport::Qos AssignmentQos() { return transport::QosFor(transport::QosClass::kCommand); }
transport::Qos TrajectoryQos() { return SharedEstimateQos(); }
transport::Qos TargetQos() { return LockstepDataQos(); }
transport::Qos PredictionQos() { return SharedEstimateQos(); }

std::optional<std::vector<vg::DroneSchedule>> AwaitAssignment(const std::string& name, transport::Transport& t,
                                                              const vg::VideographyScenario& sc,
                                                              core::TimePoint deadline) {
  transport::Qos q = AssignmentQos();
  q.depth = 32;  // reader side: a stale or hostile writer cannot push the planner's sample out
  auto r = t.CreateReader<protocol::ShotAssignmentPacket>({.topic = std::nullopt, .qos = q});
  if (!r) {
    std::cerr << name << ": " << r.error().ToString() << "\n";
    return std::nullopt;
  }
  r.value()->SetValidator(
      [](const protocol::ShotAssignmentPacket& p, std::string* why) { return protocol::IsValid(p, why); });
  std::optional<protocol::ShotAssignmentPacket> got;
  WaitUntil(
      deadline,
      [&](std::chrono::nanoseconds timeout) {
        auto s = r.value()->WaitTake(timeout);
        if (s && !s.value().empty()) got = s.value().back();
      },
      [&] { return got.has_value(); });
  if (!got) {
    if (!StopRequested()) {
      std::cerr << name << ": no shot assignment from the planner";
      const auto tot = r.value()->Total();
      if (tot.rejected > 0) std::cerr << " (" << tot.rejected << " rejected: " << r.value()->LastRejection() << ")";
      std::cerr << "\n";
    }
    return std::nullopt;
  }
  auto decoded = vg::DecodeAssignment(*got, sc.drones, sc.shots.size());
  if (!decoded) {
    std::cerr << name << ": the planner's assignment does not fit this scenario: " << decoded.error().message << "\n";
    return std::nullopt;
  }
  return std::move(decoded).value();
}

}  // namespace swarmtrack::service::videography
