#pragma once
// What the three videography services share: arguments, the scenario, the endpoints' QoS, the
// assignment wait. No algorithm code (that is common/videography).

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "swarmtrack/service/heartbeat.h"
#include "swarmtrack/service/service.h"
#include "swarmtrack/videography/flight_steps.h"
#include "swarmtrack/videography/scenario.h"
#include "swarmtrack/videography/wire.h"

namespace swarmtrack::service::videography {

namespace vg = ::swarmtrack::videography;

/// Options of the videography services beside service::ServiceArgs.
struct VideographyOptions {
  double duration_s = 0.0;  ///< --duration S: fly the lap's first S seconds (0: all of it)
  int trial = 0;            ///< --trial K: which trial lap the car drives (simulate's run K+1)
  long long seed = -1;      ///< --seed S: the scenario's seed (as simulate --seed)
  std::string json;         ///< --json FILE (world): the report
  std::string trace;        ///< --trace FILE (world): every step's drone positions (TraceCsv)
  std::string result;       ///< --result FILE (world): the trial's result (TrialSummaryText), for launch --runs
  bool recorder = false;    ///< --recorder (world): `swarmtrack record` is a lockstep participant
};

/// ParseArgs plus the options above (those that `role` takes) and the videography scenario (its
/// --set overrides, --seed). None to go on, else the exit status (0 --help, 2 bad input).
std::optional<int> Parse(int argc, char** argv, const std::string& name, const std::string& role, ServiceArgs* args,
                         VideographyOptions* opt, vg::VideographyScenario* sc);

/// The body of a videography service, after its arguments, scenario and stop handler are set up.
using Body =
    std::function<int(const ServiceArgs& args, const VideographyOptions& opt, const vg::VideographyScenario& sc)>;
/// A body that needs its participant from the start (every role but the planner, which plans first).
using ConnectedBody = std::function<int(const ServiceArgs& args, const VideographyOptions& opt,
                                        const vg::VideographyScenario& sc, transport::Transport& t)>;
/// The main() of a videography service: Parse, InstallStopHandler, then `body`. The exit status:
/// Parse's (0 --help, 2 bad input), else the body's.
int Main(int argc, char** argv, const std::string& name, const std::string& role, const Body& body);
/// The same with the participant (MakeTransport) before the body: exit 1 (printed) without one.
int Main(int argc, char** argv, const std::string& name, const std::string& role, const ConnectedBody& body);

/// Endpoints' QoS: the assignment is a command (reliable, transient-local: a late drone gets it);
/// trajectories reliable and transient-local keep-last 32 (a peer that matches late still gets the
/// step it waits for); targets reliable, volatile, keep-last 32 (the world waits for every drone's
/// reader before the first step); each drone's target prediction (its sensing to its control)
/// reliable, transient-local, keep-last 32 per drone (a drone that matches its sensing late still
/// gets step 0).
transport::Qos AssignmentQos();
transport::Qos TrajectoryQos();
transport::Qos TargetQos();
transport::Qos PredictionQos();

/// Waits (bounded by `deadline`) for the planner's assignment and decodes every drone's schedule.
/// nullopt with the reason printed on timeout, stop or a bad assignment.
std::optional<std::vector<vg::DroneSchedule>> AwaitAssignment(const std::string& name, transport::Transport& t,
                                                              const vg::VideographyScenario& sc,
                                                              core::TimePoint deadline);

/// The radio-loss channel of the peers' predictions (beside sim::Channel's state 1 and consensus 2)
/// and the seed of its loss draws (the scenario's seed: every drone of a run draws from the same
/// keyed function, as the bearing-only services do).
inline constexpr std::uint64_t kPredictionChannel = 3;
inline std::uint64_t PredictionLossSeed(const vg::VideographyScenario& sc) { return sc.seed; }

/// Seconds as a steady-clock deadline from now.
inline core::TimePoint After(double s) { return service::Now() + core::Seconds(s); }

}  // namespace swarmtrack::service::videography
