#pragma once
/// Plumbing shared by the swarmtrack services (world, sensing, estimator, control): command line,
/// scenario, transport, stop signals, lockstep participation. No algorithm code lives here.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "swarmtrack/control/setpoint.h"
#include "swarmtrack/core/clock.h"
#include "swarmtrack/protocol/admission.h"
#include "swarmtrack/protocol/packets.h"
#include "swarmtrack/scenario/scenario.h"
#include "swarmtrack/transport/transport.h"

namespace CLI {
class App;
}  // namespace CLI

namespace swarmtrack::service {

/// The services' clock: the host's monotonic clock (core::SteadyClock, CLOCK_MONOTONIC, the clock of
/// the packets' send_mono_ns). Every deadline, lease, pace and wait of a service reads it through
/// here; what decides by time inside a step (round timing, peer leases) takes a core::Clock or a
/// TimePoint from it, so unit tests give those a core::FakeClock.
inline core::Clock& ServiceClock() { return core::SteadyClock::Instance(); }
/// ServiceClock().Now().
inline core::TimePoint Now() { return ServiceClock().Now(); }
/// Sleeps `d` on the services' clock.
template <class Rep, class Period>
void SleepFor(std::chrono::duration<Rep, Period> d) {
  ServiceClock().SleepFor(std::chrono::duration_cast<core::Duration>(d));
}
/// Sleeps until `t` on the services' clock.
inline void SleepUntil(core::TimePoint t) { ServiceClock().SleepUntil(t); }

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
  transport::Discovery discovery = transport::Discovery::kUnicast;  ///< --discovery
  std::string discovery_server;     ///< --discovery-server A.B.C.D:PORT (--discovery server)
  /// --dds-peers A.B.C.D,...: unicast discovery peers on other hosts, added to 127.0.0.1 (this host's
  /// other processes). Empty: this host only.
  std::vector<std::string> peers;
  std::string security_dir;         ///< --security DIR: DDS Security material (`swarmtrack security init`)
  /// --radio-range network: the radio range C_r is applied by the network (`swarmtrack netlab
  /// --radio-range network`: nftables rules updated every step from the world's positions), not by
  /// the readers. Default (app): the readers drop what comes from beyond C_r.
  bool radio_in_network = false;
  /// --recorded: a recorder (`launch --record`/`--foxglove`) reads every topic of this run. Each
  /// writer then waits for one reader more before the run starts (ExpectedReaders): counted
  /// without it, the recorder's reader could stand in for a swarm reader not yet matched, whose
  /// first volatile samples would then never reach it (a process dropped at step 0).
  bool recorded = false;
  /// Readers a writer of this process waits for: `swarm` (the swarm's own) plus the recorder's.
  std::size_t ExpectedReaders(std::size_t swarm) const { return swarm + (recorded ? 1 : 0); }
  /// --estimate-readers N (swarmtrack-estimator only): readers of this run's target estimates
  /// outside it, e.g. a chameleon fusing the swarm's estimates (`swarmtrack-chameleon-control
  /// --peers`). The estimate writer waits for them too before the run starts, for the reason
  /// `recorded` gives: in lockstep the swarm may be seconds of simulated time on before a reader
  /// that matched late gets anything, and the estimates before that never reach it.
  std::size_t estimate_readers = 0;
};
/// Upper bound of --estimate-readers (estimator, swarmtrack launch / vehicle / compose / netlab).
inline constexpr int kMaxEstimateReaders = 1024;

/// The DDS Security identity of a process: "v<vehicle>-<role>" for a vehicle's process, "<role>"
/// otherwise, where role is the service name without "swarmtrack-" ("world", "estimator", ...).
std::string SecurityRole(const std::string& service_name, int vehicle);

/// Parses the common options (plus `extra`, which adds a service's own options to the parser).
/// None to go on, else the exit status (0 for --help, 2 for bad arguments) with the message printed.
std::optional<int> ParseArgs(int argc, char** argv, const std::string& name, bool needs_vehicle, ServiceArgs* out,
                             const std::function<void(CLI::App&)>& extra = {});

/// Loads the scenario with overrides; prints errors. False = exit 2.
bool LoadScenario(const std::string& name, const ServiceArgs& args, scenario::Scenario* sc);

/// Creates the participant; prints the error. nullptr = exit 1.
/// `vehicles` (if > 0) sizes unicast discovery: at least 3 n + 1 swarm processes plus 16 tools per
/// host (never fewer than the transport's default of 100).
std::unique_ptr<transport::Transport> MakeTransport(const std::string& name, const ServiceArgs& args, int vehicles = 0);

/// The radio emulation of vehicle `args.vehicle` from the scenario's [radio] section (delay, loss per
/// metre; seeded with run 0's seed sim::RunSeed(seed, 0), as `simulate`'s first run, so each link
/// draws the same jitter in both), or std::nullopt when there is none to emulate or the process
/// is not a vehicle's. Every vehicle service's transport applies it to its radio readers (consensus,
/// vehicle state): the same on every vendor, counted per link (LinkCounters::delayed, delay_*_s).
/// In lockstep (no --realtime) the delay is on the transport's RunClock (RadioEmulation::run_time).
std::optional<transport::RadioEmulation> RadioEmulationOf(const ServiceArgs& args, const scenario::Scenario& sc);

/// Steps a radio delay on the lockstep run clock can hold a vehicle state for (its largest delay,
/// delay_s + delay_per_m_s * 2 C_r + delay_jitter_s, in steps, rounded up): the state admission
/// windows accept that many steps behind, so a late state is heard when it comes due, as in
/// sim::Simulation. 0 without a delay or with --realtime.
std::uint64_t RunClockDelaySteps(const ServiceArgs& args, const scenario::Scenario& sc);

/// The emulated loss of a vehicle's radio links (probability `loss`, plus the scenario's per-metre
/// term that the transport adds): keyed by (run seed, channel, sender, receiver, header.sequence)
/// exactly as sim::Radio, so whether a packet is lost depends on the packet, never on when or in which
/// order it arrived, and a lossy lockstep run loses what `swarmtrack simulate` loses. The estimator
/// and the control process of a vehicle use the same state loss (in the simulator they share one
/// neighbour table).
transport::LossModel<protocol::ConsensusPacket> ConsensusLoss(const scenario::Scenario& sc, VehicleId receiver,
                                                              double loss);
transport::LossModel<protocol::VehicleStatePacket> StateLoss(const scenario::Scenario& sc, VehicleId receiver,
                                                             double loss);

/// MakeTransport for a vehicle's process: sized for `sc.vehicles`, with RadioEmulationOf(args, sc).
std::unique_ptr<transport::Transport> MakeTransport(const std::string& name, const ServiceArgs& args,
                                                    const scenario::Scenario& sc);

/// SIGINT/SIGTERM set this flag (installed by InstallStopHandler).
void InstallStopHandler();
bool StopRequested();
/// Blocks until SIGINT/SIGTERM (InstallStopHandler first), without waking in between.
void WaitForStop();

/// QoS of per-step data in lockstep: reliable, transient-local, keep-last 32 per key (QOS.md).
transport::Qos LockstepDataQos();
/// QoS of the shared target-estimate topic (swarmtrack/target_estimate): LockstepDataQos but
/// transient-local, so a vehicle that matches a peer late still gets the peer's recent estimates
/// (its first step among them): two chameleons that pace each other through their estimates would
/// otherwise wait for each other forever when one step's sample went out before the match.
inline transport::Qos SharedEstimateQos() {
  transport::Qos q = LockstepDataQos();
  q.durability = transport::Durability::kTransientLocal;
  return q;
}
/// Reader-side QoS of a topic class with a deeper history: the same reliability and durability (so it
/// matches exactly the same writers) but keep-last `depth` per key. History depth is local to the
/// reader; with the class depth, any other writer of the same key (a stale or hostile one) could push
/// the legitimate sample of this step out of the reader before it is taken. 32 for the classes that
/// keep few samples per key (commands: 1, clock: 4).
transport::Qos DeepReaderQos(transport::QosClass qos_class, std::int32_t depth = 32);
/// Keep-last depth per key of the services' readers of per-step data (vehicle_state, consensus,
/// observation, target_estimate, ground_truth), 8x any writer's (32). A writer that matches a reader
/// late delivers its whole transient-local history at once, up to its own depth per key; with a
/// reader depth of 32 that burst (a hostile participant joining mid-run) pushed the genuine sample of
/// the step out of the reader before it was taken, and the step went without it.
constexpr std::int32_t kStepDataReaderDepth = 256;
/// Reader-side QoS of per-step data: DeepReaderQos of LockstepDataQos's class, kStepDataReaderDepth.
inline transport::Qos StepDataReaderQos() {
  return DeepReaderQos(transport::QosClass::kExchange, kStepDataReaderDepth);
}

/// Deadline of one step of a process, from when it got the tick: `fraction` of the world's lease
/// (lockstep) or of dt (real time). The fractions grow along the data flow (sensing 0.2, estimator
/// 0.5, control 0.7, world 1.0), so when a process dies, whoever waits for it gives up before whoever
/// waits for them: one crash drops one process, not the whole chain downstream of it.
core::TimePoint StepDeadline(const ServiceArgs& args, double dt_s, double fraction);

/// Wall-clock milliseconds left until `deadline` (>= 0).
std::chrono::nanoseconds Remaining(core::TimePoint deadline);

/// Repeats `poll` until `done()` or the deadline or a stop request; returns done(). `poll(t)` must
/// block (event-driven, on a reader's Wait) for at most `t` and only while something is missing:
/// either Wait then Take (WaitTake), or Take, return if complete, else Wait on the reader of a
/// missing item. Take-then-Wait without the completeness check sleeps a whole slice after the last
/// sample arrived (that was ~100 ms per lockstep step). The slice (100 ms) only bounds the reaction
/// to a stop request; it is not a polling period.
bool WaitUntil(core::TimePoint deadline, const std::function<void(std::chrono::nanoseconds)>& poll,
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

/// Topic of data that stays inside one vehicle (plus the world): `base` + "/v<vehicle>", e.g.
/// swarmtrack/observation/v3 (sensing -> estimator) and swarmtrack/target_estimate/v3 (estimator ->
/// sensing, control, world). One topic per vehicle instead of one shared topic: a sample reaches only
/// the 1-3 readers that use it, not every process of every vehicle (n^2 useless deliveries and
/// wake-ups per step otherwise).
std::string VehicleTopic(std::string_view base, VehicleId vehicle);

/// ClockTick: the run has not started; every process answers with StepDone kReadyStep. Transient-
/// local, so a process that matches the world late still gets it. Hearing it (validated: sender is
/// the world) proves the world -> process clock path; the world hearing the answer proves the way
/// back. Matched-endpoint counts alone cannot prove either: any other writer of the topic (a tool, a
/// hostile participant) counts as a match.
inline constexpr std::uint64_t kStandbyStep = ~std::uint64_t{0};
inline constexpr std::uint64_t kReadyStep = ~std::uint64_t{0};     ///< StepDone: endpoints matched, standby heard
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

/// Creates a process's endpoints and keeps the first failure, naming the endpoint (reader or
/// writer, full topic name) and the transport's error: a service creates them all, then checks
/// ok() once and reports error(), so a failure says which endpoint and why.
class Endpoints {
 public:
  explicit Endpoints(transport::Transport& t) : t_(t) {}
  /// The reader, or nullptr (error() says why).
  template <typename T>
  std::unique_ptr<transport::Reader<T>> Reader(const transport::EndpointOptions& opts = {}) {
    return Kept("reader", TopicOf<T>(opts), t_.CreateReader<T>(opts));
  }
  /// The writer, or nullptr (error() says why).
  template <typename T>
  std::unique_ptr<transport::Writer<T>> Writer(const transport::EndpointOptions& opts = {}) {
    return Kept("writer", TopicOf<T>(opts), t_.CreateWriter<T>(opts));
  }
  bool ok() const { return error_.empty(); }
  /// "cannot create the reader of TOPIC: <transport's error>" for the first failure; "" if none.
  const std::string& error() const { return error_; }

 private:
  template <typename T>
  std::string TopicOf(const transport::EndpointOptions& opts) const {
    return t_.options().topic_prefix + (opts.topic ? *opts.topic : std::string(transport::MessageTraits<T>::kTopic));
  }
  template <typename E>
  std::unique_ptr<E> Kept(const char* kind, const std::string& topic, transport::Result<std::unique_ptr<E>> r) {
    if (r) return std::move(r).value();
    if (error_.empty())
      error_ = std::string("cannot create the ") + kind + " of " + topic + ": " + r.error().ToString();
    return nullptr;
  }

  transport::Transport& t_;
  std::string error_;
};

/// With --radio-range network: whom a vehicle's process waits for in lockstep. The network drops
/// what comes from beyond C_r, so a lockstep step cannot wait for every live vehicle; it waits for
/// those the world's ground truth of the step puts within C_r (the same positions and the same test,
/// transport::RadioRange::Within, as netlab's range controller, which applied them before the step
/// began). This is the lockstep's oracle of which links exist, never a filter: whatever arrives is
/// used, and counted by the receiver if the truth puts its sender beyond C_r (must stay 0).
class NetworkRange {
 public:
  NetworkRange(transport::Transport& t, VehicleId self, double range_m);
  bool ok() const { return reader_ != nullptr; }
  /// Why the ground-truth reader could not be created ("" when ok()).
  const std::string& error() const { return error_; }
  /// The world's ground-truth writer must be matched before the run.
  MatchCheck Check();
  /// Takes the truth of step `k` (waiting for it up to `deadline`). False if it did not come: then
  /// every vehicle counts as reachable (the lease drops who does not answer).
  bool Update(std::uint64_t k, core::TimePoint deadline);
  /// Vehicle `j` is within C_r of this vehicle at the step of the last Update (true ones only).
  bool Reachable(VehicleId j) const { return j < reach_.size() ? reach_[j] != 0 : true; }

 private:
  std::unique_ptr<transport::Reader<transport::GroundTruthPacket>> reader_;
  std::string error_;
  VehicleId self_;
  double range_m_;
  std::vector<char> reach_;
  std::optional<transport::GroundTruthPacket> early_;  ///< a truth of a later step taken early
};
inline std::vector<MatchCheck> Concat(std::vector<MatchCheck> a, std::vector<MatchCheck> b) {
  for (auto& c : b) a.push_back(std::move(c));
  return a;
}
/// Waits (blocking, bounded by the deadline) until every check holds; prints what is missing.
bool WaitMatched(const std::string& name, const std::vector<MatchCheck>& checks, core::TimePoint deadline);

class Heartbeat;

/// Lockstep participant (sensing, estimator, control): waits for ticks, acknowledges steps.
class Participant {
 public:
  Participant(transport::Transport& t, ProcessId id);
  bool ok() const { return ok_; }
  const std::string& error() const { return error_; }
  /// Announces "ready" (StepDone with kReadyStep). NextTick does it when the world's standby tick
  /// arrives (and repeats it until the first step), so call it only after every endpoint matched.
  void Ready();
  /// Its endpoints as discovery checks (the world's clock writer and step-done reader).
  std::vector<MatchCheck> Checks();
  /// Next tick with a step newer than the last one handled, or nullopt on stop request / stop tick.
  std::optional<transport::ClockTickPacket> NextTick();
  void Done(std::uint64_t step, std::int64_t compute_ns);
  /// Every acknowledged step becomes the heartbeat's last completed step, and the clock reader and
  /// step-done writer count in its sums (call before h->Start()).
  void SetHeartbeat(Heartbeat* h);
  /// The lockstep loop: `step` for every tick, each acknowledged with its compute time (ready is
  /// announced in NextTick, on the world's standby tick).
  template <typename Step>
  void Run(Step&& step) {
    while (auto tick = NextTick()) {
      const auto t0 = service::Now();
      step(*tick);
      Done(tick->step, std::chrono::duration_cast<std::chrono::nanoseconds>(service::Now() - t0).count());
    }
  }
  std::uint64_t sequence() { return ++sequence_; }
  /// Ticks with the world's sender id from a writer other than the one of the world's first tick
  /// (the standby tick it publishes before anything else): ignored, stop ticks too.
  std::uint64_t foreign_ticks() const { return clock_pin_.foreign(); }

 private:
  ProcessId id_;
  std::shared_ptr<transport::RunClock> run_clock_;  ///< set to each tick's sim_time_ns
  protocol::WriterPin clock_pin_{0};  ///< never rebinds: the world does not restart
  std::unique_ptr<transport::Reader<transport::ClockTickPacket>> ticks_;
  std::unique_ptr<transport::Writer<transport::StepDonePacket>> done_;
  std::vector<transport::ClockTickPacket> pending_;
  bool have_last_ = false;
  bool heard_world_ = false;  ///< a valid world tick (standby or step) arrived
  std::uint64_t last_step_ = 0;
  bool stopped_ = false;
  std::uint64_t sequence_ = 0;
  std::uint64_t done_sequence_ = 0;
  Heartbeat* heartbeat_ = nullptr;
  bool ok_ = false;
  std::string error_;
};

/// The first set-up failure of a vehicle's process: of its endpoints, its lockstep participant,
/// then its network range (--radio-range network, when it has one); "" when all were created.
std::string SetupError(const Endpoints& endpoints, const Participant& lockstep,
                       const std::optional<NetworkRange>& network_range = std::nullopt);

/// Admission of per-step samples off the wire (observations, estimates, vehicle states): protocol::
/// IsValid; a sender that is `own` (if not kInvalidVehicle) or one of the scenario's `vehicles`; a step
/// inside `window` around the receiver's own step `*now` (so a step of 2^62 is simply rejected); the
/// writer bound to the sender (protocol::WriterPin, rebound after `rebind_after_steps` of silence: a
/// restarted process); and per sender a step newer than the last admitted one (a replay or duplicate
/// is rejected). Only a sample that passes every check moves the per-sender mark, so no single
/// packet can make the genuine ones look like replays. Installs the reader's validator (stateless
/// checks) and writer check (stateful ones); `*now` must outlive the reader and is read under the
/// reader's lock, from the thread that calls Take().
template <typename T>
class StepAdmission {
 public:
  StepAdmission(VehicleId own, std::size_t vehicles, protocol::StepWindow window, const std::uint64_t* now,
                std::uint64_t rebind_after_steps = 2)
      : own_(own), vehicles_(vehicles), window_(window), now_(now), pin_(rebind_after_steps) {}
  void Install(transport::Reader<T>& r) {
    r.SetValidator([this](const T& p, std::string* why) {
      if (!protocol::IsValid(p, why)) return false;
      if (own_ != kInvalidVehicle ? p.header.sender != own_ : p.header.sender >= vehicles_)
        return (*why = own_ != kInvalidVehicle ? "not this vehicle's sample" : "unknown sender", false);
      if (!window_.Contains(p.step, *now_, why)) {
        ++outside_window_;
        return false;
      }
      return true;
    });
    r.SetWriterCheck([this](const T& p, std::uint64_t writer, std::string* why) {
      auto it = next_.find(p.header.sender);
      if (it != next_.end() && p.step < it->second) return (*why = "replayed or duplicate step", false);
      if (pin_.Check(p.header.sender, writer, *now_) == protocol::WriterPin::Verdict::kForeign)
        return (*why = "not from the writer that speaks for this sender", false);
      next_[p.header.sender] = p.step + 1;
      return true;
    });
  }
  std::uint64_t outside_window() const { return outside_window_; }
  std::uint64_t foreign_writer() const { return pin_.foreign(); }
  std::uint64_t rebound() const { return pin_.rebound(); }
  nlohmann::json Json() const {
    return {{"outside_window", outside_window_}, {"foreign_writer", pin_.foreign()}, {"rebound", pin_.rebound()}};
  }

 private:
  VehicleId own_;
  std::size_t vehicles_;
  protocol::StepWindow window_;
  const std::uint64_t* now_;
  protocol::WriterPin pin_;
  std::map<VehicleId, std::uint64_t> next_;
  std::uint64_t outside_window_ = 0;
};

/// Per-link counters as JSON {"sender": {...}}: received, accepted, dropped_range, dropped_loss, rejected,
/// delayed, delay_mean_s, delay_max_s.
nlohmann::json CountersJson(const std::map<VehicleId, transport::LinkCounters>& c);

/// control::Setpoint <-> SetpointPacket (position, velocity feed-forward, gimbal look-at point; yaw
/// and yaw rate are not controlled: NaN). Decode rejects non-finite or out-of-range values.
transport::SetpointPacket EncodeSetpoint(const control::Setpoint& sp);
bool DecodeSetpoint(const transport::SetpointPacket& p, control::Setpoint* sp);

/// With SWARMTRACK_TRACE=1 in the environment: one line "TRACE <monotonic us> <who> <what> <step>"
/// on stderr (CLOCK_MONOTONIC is host-wide, so the logs of all processes merge into one timeline).
void Trace(const std::string& who, const char* what, std::uint64_t step);

/// Writes `j` to run_dir/file (no-op without a run dir).
void WriteRunFile(const ServiceArgs& args, const std::string& file, const std::string& text);

/// How long, at the end of a run, a writer of reliable per-step data waits for its readers'
/// acknowledgments (AwaitAcknowledged) and the estimator for vehicle states behind (its drain).
/// Under heavy loss a sample may still be in repair when the stop tick comes; it dies with its
/// writer (measured: 5 of 10 000 vehicle states never arrived at 50 % loss without the wait).
inline constexpr std::chrono::seconds kExitRepairLimit{3};

/// Waits up to `limit` until every matched reader acknowledged all `writer` wrote; says on stderr
/// (with `name` and `topic`) when they did not, or the transport failed. Returns true if they did.
template <typename T>
bool AwaitAcknowledged(const std::string& name, const char* topic, transport::Writer<T>& writer,
                       std::chrono::nanoseconds limit = kExitRepairLimit) {
  const auto acked = writer.WaitForAcknowledgments(limit);
  if (acked.ok() && acked.value()) return true;
  std::cerr << name << ": " << topic << ": ";
  if (acked.ok()) {
    std::cerr << "not acknowledged by every matched reader within " << std::chrono::duration<double>(limit).count()
              << " s at exit (a reader whose process ended unannounced counts until its lease ends)\n";
  } else {
    std::cerr << "waiting for acknowledgments: " << acked.error().ToString() << "\n";
  }
  return false;
}

/// How long a service's teardown (its endpoints, then the DDS participant) may take after its work
/// is done and reported.
inline constexpr std::chrono::seconds kTeardownLimit{10};
/// Called when a service's work is done, before its endpoints and transport are destroyed: flushes
/// stdout and stderr (the summary line is written before anything can hang), and if the process is
/// still alive `limit` later, says so on stderr and ends it with `exit_code`. A Fast DDS 2.9.1
/// participant's deletion was seen to hang for good (once in ~1000 chameleon runs, after the run's
/// last step and summary): that must not hang whoever waits for the process. Returns `exit_code`
/// (`return BoundTeardown(name, Run());`).
int BoundTeardown(const std::string& name, int exit_code, std::chrono::seconds limit = kTeardownLimit);

/// The whole main() of a vehicle service: parse the arguments, load the scenario, set up the
/// transport, construct `Service(args, scenario, transport)` and run it. Exit status: 2 for bad
/// arguments or configuration, 1 for a transport or start-up failure, else what Run() returns.
/// `options` registers the service's own options (into the args) beside the common ones.
template <typename Service>
int RunVehicleService(int argc, char** argv, const std::string& name,
                      const std::function<void(CLI::App&, ServiceArgs*)>& options = {}) {
  ServiceArgs args;
  const std::function<void(CLI::App&)> extra = [&](CLI::App& app) {
    if (options) options(app, &args);
  };
  if (const auto rc = ParseArgs(argc, argv, name, true, &args, extra)) return *rc;
  scenario::Scenario sc;
  if (!LoadScenario(name, args, &sc)) return 2;
  InstallStopHandler();
  auto t = MakeTransport(name, args, sc);
  if (!t) return 1;
  Service s(args, sc, *t);
  if (!s.error().empty()) {
    std::cerr << name << ": " << s.error() << "\n";
    return 1;
  }
  return BoundTeardown(name, s.Run());
}

}  // namespace swarmtrack::service
