#pragma once
/// Plumbing shared by the swarmtrack services (world, sensing, estimator, control): command line,
/// scenario, transport, stop signals, lockstep participation. No algorithm code lives here.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "swarmtrack/control/setpoint.h"
#include "swarmtrack/scenario/scenario.h"
#include "swarmtrack/transport/transport.h"

namespace swarmtrack::service {

using Clock = std::chrono::steady_clock;

/// Options every service takes.
struct ServiceArgs {
  int vehicle = -1;                 ///< --vehicle N (not the world)
  std::string scenario_path;        ///< --scenario FILE
  std::vector<std::string> sets;    ///< --set k=v
  transport::Vendor vendor = transport::Vendor::kFastDds;  ///< --dds
  std::uint32_t domain = 0;         ///< --domain D
  std::string prefix;               ///< --prefix P (topic prefix)
  bool realtime = false;            ///< --realtime
  std::string run_dir;              ///< --run-dir DIR: diagnostics files
  double lease_s = 2.0;             ///< --lease S: a silent peer is dropped after this
  double discovery_timeout_s = 60.0;  ///< --discovery-timeout S
  double loss = -1.0;               ///< --loss P: emulated loss on every received link (<0: scenario's)
};

/// Parses the common options (plus `extra` hook to add more). Returns -1 to continue, else an exit
/// status (0 for --help, 2 for bad arguments) with the message printed.
int ParseArgs(int argc, char** argv, const std::string& name, bool needs_vehicle, ServiceArgs* out,
              const std::function<void(void* cli_app)>& extra = {});

/// Loads the scenario with overrides; prints errors. False = exit 2.
bool LoadScenario(const std::string& name, const ServiceArgs& args, scenario::Scenario* sc);

/// Creates the participant; prints the error. nullptr = exit 1.
std::unique_ptr<transport::Transport> MakeTransport(const std::string& name, const ServiceArgs& args);

/// SIGINT/SIGTERM set this flag (installed by InstallStopHandler).
void InstallStopHandler();
bool StopRequested();

/// QoS of per-step data in lockstep: reliable, volatile, keep-last 32 per key.
transport::Qos LockstepDataQos();

/// Wall-clock milliseconds left until `deadline` (>= 0).
std::chrono::nanoseconds Remaining(Clock::time_point deadline);

/// Repeats `poll` (which should WaitTake with the given timeout and consume) until `done()` or the
/// deadline or a stop request. Returns done().
bool WaitUntil(Clock::time_point deadline, const std::function<void(std::chrono::nanoseconds)>& poll,
               const std::function<bool()>& done);

/// Identity of a lockstep participant.
struct ProcessId {
  VehicleId vehicle = kInvalidVehicle;
  transport::ProcessKind kind = transport::ProcessKind::kTool;
  friend auto operator<=>(const ProcessId&, const ProcessId&) = default;
};
std::string ToString(const ProcessId& p);
/// StepDone topic of one process kind. One topic per kind because Fast DDS 2.9 readers default to
/// max_instances = 10 (the transport does not raise it yet) and StepDone has one instance per
/// (vehicle, process): per kind that is one instance per vehicle.
std::string StepDoneTopic(transport::ProcessKind kind);

inline constexpr std::uint64_t kReadyStep = ~std::uint64_t{0};     ///< StepDone: endpoints matched
inline constexpr std::uint64_t kStopAckStep = ~std::uint64_t{0} - 1;  ///< StepDone: stop tick seen

/// One endpoint that must match `wanted` peers before the process is ready.
struct MatchCheck {
  std::string what;
  std::size_t wanted = 0;
  std::function<bool(std::chrono::nanoseconds)> wait;  ///< blocks until matched >= wanted or timeout
  std::function<std::size_t()> matched;
};
template <typename T>
MatchCheck Readers(const std::string& what, transport::Writer<T>& w, std::size_t wanted) {
  return {what + " readers", wanted,
          [&w, wanted](std::chrono::nanoseconds t) {
            auto r = w.WaitForReaders(wanted, t);
            return r.ok() && r.value();
          },
          [&w] {
            auto r = w.MatchedReaders();
            return r.ok() ? r.value() : std::size_t{0};
          }};
}
template <typename T>
MatchCheck Writers(const std::string& what, transport::Reader<T>& rd, std::size_t wanted) {
  return {what + " writers", wanted,
          [&rd, wanted](std::chrono::nanoseconds t) {
            auto r = rd.WaitForWriters(wanted, t);
            return r.ok() && r.value();
          },
          [&rd] {
            auto r = rd.MatchedWriters();
            return r.ok() ? r.value() : std::size_t{0};
          }};
}
inline std::vector<MatchCheck> Concat(std::vector<MatchCheck> a, std::vector<MatchCheck> b) {
  for (auto& c : b) a.push_back(std::move(c));
  return a;
}
/// Waits (blocking, bounded by the deadline) until every check holds; prints what is missing.
bool WaitMatched(const std::string& name, const std::vector<MatchCheck>& checks, Clock::time_point deadline);

/// Lockstep participant (sensing, estimator, control): waits for ticks, acknowledges steps.
class Participant {
 public:
  Participant(transport::Transport& t, ProcessId id);
  bool ok() const { return ok_; }
  const std::string& error() const { return error_; }
  /// Announces "ready" (StepDone with kReadyStep) once all endpoints matched.
  void Ready();
  /// Its endpoints as discovery checks (the world's clock writer and step-done reader).
  std::vector<MatchCheck> Checks();
  /// Next tick with a step newer than the last one handled, or nullopt on stop request / stop tick.
  std::optional<transport::ClockTickPacket> NextTick();
  void Done(std::uint64_t step, std::int64_t compute_ns);
  std::uint64_t sequence() { return ++sequence_; }

 private:
  ProcessId id_;
  std::unique_ptr<transport::Reader<transport::ClockTickPacket>> ticks_;
  std::unique_ptr<transport::Writer<transport::StepDonePacket>> done_;
  std::vector<transport::ClockTickPacket> pending_;
  bool have_last_ = false;
  std::uint64_t last_step_ = 0;
  bool stopped_ = false;
  std::uint64_t sequence_ = 0;
  std::uint64_t done_sequence_ = 0;
  bool ok_ = false;
  std::string error_;
};

/// Per-link counters as JSON {"sender": {...}}.
nlohmann::json CountersJson(const std::map<VehicleId, transport::LinkCounters>& c);

/// SetpointPacket has no look-at point (the gimbal reference of control::Setpoint). Until the
/// message gets one, the services carry look_at.x in yaw_rad and look_at.y in yaw_rate_rad_s.
transport::SetpointPacket EncodeSetpoint(const control::Setpoint& sp);
bool DecodeSetpoint(const transport::SetpointPacket& p, control::Setpoint* sp);

/// Writes `j` to run_dir/file (no-op without a run dir).
void WriteRunFile(const ServiceArgs& args, const std::string& file, const std::string& text);

}  // namespace swarmtrack::service
