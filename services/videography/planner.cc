// swarmtrack-videography-planner --scenario scenarios/videography/F.toml [--set k=v]... [--seed S]
//
// The shot planner of a videography team (Ray et al. 2021, Algorithm 1: common/videography's
// PlanShots): plans once, publishes the assignment (every drone's shots with the window of x̃ it
// flies) on swarmtrack/videography/assignment, reliable and transient-local, so a drone that starts
// late still gets it, and keeps it available until stopped (SIGINT/SIGTERM). Exit: 0 stopped after
// publishing, 1 transport failure, 2 bad arguments or scenario, 3 no assignment (infeasible, or the
// time limit without a solution: the diagnosis is printed, as plan-shots does).

#include <iostream>

#include "common.h"

using namespace swarmtrack;  // NOLINT
namespace sv = swarmtrack::service::videography;
namespace vg = swarmtrack::videography;

namespace {
constexpr const char* kName = "swarmtrack-videography-planner";
}

namespace {
int Run(const service::ServiceArgs& args, const sv::VideographyOptions& /*opt*/, const vg::VideographyScenario& sc) {
  vg::IlpOptions io;
  io.time_limit_s = sc.planner.time_limit_s;
  auto planned = vg::PlanShots(sc, io);
  if (!planned) return (std::cerr << kName << ": " << planned.error().message << "\n", 2);
  const vg::Plan plan = std::move(planned).value();
  if (plan.result.assignment.empty()) {
    std::cerr << kName << ": no shot assignment (" << vg::ToString(plan.result.status) << ")"
              << (plan.result.diagnosis.empty() ? "" : ": " + plan.result.diagnosis) << "\n";
    return 3;
  }
  const auto encoded = vg::EncodeAssignment(plan, sc.drones, sc.shots.size(), 1);
  if (!encoded) return (std::cerr << kName << ": " << encoded.error().message << "\n", 2);
  const protocol::ShotAssignmentPacket& packet = *encoded;
  auto t = service::MakeTransport(kName, args);
  if (!t) return 1;
  auto w = t->CreateWriter<protocol::ShotAssignmentPacket>({.topic = std::nullopt, .qos = sv::AssignmentQos()});
  if (!w) return (std::cerr << kName << ": " << w.error().ToString() << "\n", 1);
  // About 1 Hz until the run is over, as every process of the swarm (a ground process: kind tool).
  service::Heartbeat heartbeat(*t, {protocol::kPlannerSender, transport::ProcessKind::kTool});
  heartbeat.Count(*w.value());
  if (!heartbeat.ok()) std::cerr << kName << ": no heartbeats: " << heartbeat.error() << "\n";
  heartbeat.Start();
  heartbeat.SetState(transport::ProcessState::kRunning);
  if (auto s = w.value()->Write(packet); !s.ok())
    return (std::cerr << kName << ": " << s.error().ToString() << "\n", 1);
  std::cout << "{\"process\": \"" << kName << "\", \"status\": \"" << vg::ToString(plan.result.status)
            << "\", \"objective\": " << plan.result.objective << ", \"assigned\": " << plan.result.assignment.size()
            << "}" << std::endl;
  // Transient-local: the sample lives as long as its writer. Stay until the run is over.
  service::WaitForStop();
  return 0;
}
}  // namespace

int main(int argc, char** argv) { return sv::Main(argc, argv, kName, "planner", sv::Body(Run)); }
