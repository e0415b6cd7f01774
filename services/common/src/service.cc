#include "swarmtrack/service/service.h"

#include <semaphore.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <mutex>
#include <thread>

#include "swarmtrack/core/check.h"
#include "swarmtrack/core/clock.h"
#include "swarmtrack/protocol/topic_names.h"
#include "swarmtrack/service/heartbeat.h"
#include "swarmtrack/sim/radio.h"
#include "swarmtrack/sim/simulation.h"

namespace swarmtrack::service {
namespace {
std::atomic<bool> g_stop{false};
// Posted by the handler (sem_post is async-signal-safe), so WaitForStop sleeps instead of polling.
sem_t g_stop_posted;
std::once_flag g_stop_posted_init;
void InitStopSemaphore() {
  std::call_once(g_stop_posted_init, [] { SWARMTRACK_CHECK(sem_init(&g_stop_posted, 0, 0) == 0, "sem_init"); });
}
extern "C" void OnStopSignal(int /*sig*/) {
  g_stop.store(true);
  sem_post(&g_stop_posted);
}
}  // namespace

std::optional<int> ParseArgs(int argc, char** argv, const std::string& name, bool needs_vehicle, ServiceArgs* out,
                             const std::function<void(CLI::App&)>& extra) {
  CLI::App app{name + ": swarmtrack service", name};
  std::string dds = "fastdds";
  int domain = 0;
  if (needs_vehicle) app.add_option("--vehicle", out->vehicle, "vehicle index (0-based)")->required();
  app.add_option("--scenario", out->scenario_path, "scenario file (TOML)")->required();
  app.add_option("--set", out->sets, "override a scenario field, key=value");
  app.add_option("--dds", dds, "fastdds | cyclonedds");
  app.add_option("--domain", domain, "DDS domain id (0..232)");
  app.add_option("--prefix", out->prefix, "topic prefix of this run");
  app.add_flag("--realtime", out->realtime, "wall-clock mode (default: lockstep)");
  app.add_option("--run-dir", out->run_dir, "directory for diagnostics files");
  app.add_option("--lease", out->lease_s, "seconds after which a silent peer is dropped");
  app.add_option("--discovery-timeout", out->discovery_timeout_s, "seconds to wait for every peer at start");
  app.add_option("--loss", out->loss, "emulated loss probability on every received link (default: scenario's)");
  std::string discovery = "unicast";
  app.add_option("--discovery", discovery, "unicast | multicast | server (Fast DDS discovery server)");
  app.add_option("--discovery-server", out->discovery_server, "--discovery server: its address, A.B.C.D:PORT");
  // Not --peers: swarmtrack-chameleon-control has that option (the vehicles whose estimates it fuses).
  app.add_option("--dds-peers", out->peers,
                 "unicast discovery: IPv4 addresses of the other hosts of the swarm (comma-separated; this host's "
                 "127.0.0.1 is always a peer)")
      ->delimiter(',');
  app.add_option("--security", out->security_dir,
                 "DDS Security: a directory made by 'swarmtrack security init' (this process uses its own identity)");
  std::string radio_range = "app";
  app.add_option("--radio-range", radio_range,
                 "app (default: the readers drop what comes from beyond C_r) | network (the network does: swarmtrack "
                 "netlab --radio-range network)");
  app.add_flag("--recorded", out->recorded,
               "a recorder reads every topic of this run (launch --record): each writer waits for it too");
  if (extra) extra(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // CLI11's own codes (109, ...) for bad arguments: 2, as documented
  }
  const std::optional<transport::Vendor> vendor = transport::ParseVendor(dds);
  if (!vendor || *vendor == transport::Vendor::kInProcess) {
    std::cerr << name << ": --dds: expected fastdds or cyclonedds, got '" << dds << "'\n";
    return 2;
  }
  out->vendor = *vendor;
  if (domain < 0 || domain > 232) {
    std::cerr << name << ": --domain: expected 0..232, got " << domain << "\n";
    return 2;
  }
  out->domain = static_cast<std::uint32_t>(domain);
  if (radio_range != "app" && radio_range != "network") {
    std::cerr << name << ": --radio-range: expected app or network, got '" << radio_range << "'\n";
    return 2;
  }
  out->radio_in_network = radio_range == "network";
  if (!transport::ParseDiscovery(discovery, &out->discovery)) {
    std::cerr << name << ": --discovery: expected unicast, multicast or server, got '" << discovery << "'\n";
    return 2;
  }
  if (out->discovery == transport::Discovery::kServer) {
    if (!transport::CapabilitiesOf(out->vendor).discovery_server) {
      std::cerr << name << ": --discovery: " << transport::NoDiscoveryServerText(out->vendor) << "\n";
      return 2;
    }
    if (const auto address = transport::ParseUdpAddress(out->discovery_server); !address) {
      std::cerr << name << ": --discovery-server: " << address.error().message << "\n";
      return 2;
    }
  } else if (!out->discovery_server.empty()) {
    std::cerr << name << ": --discovery-server needs --discovery server\n";
    return 2;
  }
  for (const auto& peer : out->peers) {
    if (const auto address = transport::ParseUdpAddress(peer + ":7400"); !address) {
      std::cerr << name << ": --dds-peers: '" << peer << "': " << address.error().message << "\n";
      return 2;
    }
  }
  if (!out->peers.empty() && out->discovery != transport::Discovery::kUnicast) {
    std::cerr << name << ": --dds-peers is for --discovery unicast\n";
    return 2;
  }
  if (!(out->lease_s > 0.0 && out->lease_s < 600.0)) {
    std::cerr << name << ": --lease: expected (0, 600) s\n";
    return 2;
  }
  if (!(out->discovery_timeout_s > 0.0 && out->discovery_timeout_s < 3600.0)) {
    std::cerr << name << ": --discovery-timeout: expected (0, 3600) s\n";
    return 2;
  }
  if (out->loss > 1.0) {
    std::cerr << name << ": --loss: expected a probability in [0, 1]\n";
    return 2;
  }
  return std::nullopt;
}

bool LoadScenario(const std::string& name, const ServiceArgs& args, scenario::Scenario* sc) {
  std::vector<scenario::Override> overrides;
  for (const auto& s : args.sets) {
    auto o = scenario::ParseOverride(s);
    if (!o) {
      std::cerr << name << ": " << o.error().message << "\n";
      return false;
    }
    overrides.push_back(std::move(o).value());
  }
  auto loaded = scenario::LoadScenario(args.scenario_path, overrides);
  if (!loaded) {
    for (const auto& e : loaded.error().Lines()) std::cerr << name << ": error: " << e << "\n";
    return false;
  }
  *sc = std::move(loaded).value();
  if (args.vehicle >= sc->vehicles) {
    std::cerr << name << ": --vehicle " << args.vehicle << ": the scenario has " << sc->vehicles << " vehicles\n";
    return false;
  }
  if (sc->vehicles > static_cast<int>(transport::kMaxTruthVehicles)) {
    std::cerr << name << ": error: field 'vehicles': at most " << transport::kMaxTruthVehicles
              << " (the services' limit: GroundTruth carries that many) (got " << sc->vehicles << ")\n";
    return false;
  }
  return true;
}

std::optional<transport::RadioEmulation> RadioEmulationOf(const ServiceArgs& args, const scenario::Scenario& sc) {
  if (args.vehicle < 0 || args.vehicle > 0xFFFF) return std::nullopt;
  if (!sc.radio.has_delay() && !(sc.radio.loss_per_m > 0.0)) return std::nullopt;
  transport::RadioEmulation r;
  r.receiver = static_cast<VehicleId>(args.vehicle);
  // Run 0's seed, as the loss models and `simulate`'s first run: the same jitter draws per link.
  r.seed = sim::RunSeed(sc.seed, 0);
  r.delay_s = sc.radio.delay_s;
  r.delay_per_m_s = sc.radio.delay_per_m_s;
  r.delay_jitter_s = sc.radio.delay_jitter_s;
  r.loss_per_m = sc.radio.loss_per_m;
  r.run_time = !args.realtime;  // lockstep: the delay follows the run's clock (QOS.md, "Radio emulation")
  return r;
}

std::uint64_t RunClockDelaySteps(const ServiceArgs& args, const scenario::Scenario& sc) {
  if (args.realtime || !sc.radio.has_delay() || !(sc.dt_s > 0.0)) return 0;
  const double max_s = sc.radio.delay_s + sc.radio.delay_per_m_s * 2.0 * sc.radio.range_m + sc.radio.delay_jitter_s;
  return static_cast<std::uint64_t>(std::ceil(max_s / sc.dt_s));
}

transport::LossModel<protocol::ConsensusPacket> ConsensusLoss(const scenario::Scenario& sc, VehicleId receiver,
                                                              double loss) {
  transport::LossModel<protocol::ConsensusPacket> m{sim::RunSeed(sc.seed, 0), receiver, loss, {}, {}, 0};
  m.channel = static_cast<std::uint64_t>(sim::Channel::kConsensus);
  m.packet_id = [](const protocol::ConsensusPacket& p) { return p.header.sequence; };
  return m;
}

transport::LossModel<protocol::VehicleStatePacket> StateLoss(const scenario::Scenario& sc, VehicleId receiver,
                                                             double loss) {
  transport::LossModel<protocol::VehicleStatePacket> m{sim::RunSeed(sc.seed, 0), receiver, loss, {}, {}, 0};
  m.channel = static_cast<std::uint64_t>(sim::Channel::kState);
  m.packet_id = [](const protocol::VehicleStatePacket& p) { return p.header.sequence; };
  return m;
}

std::string SecurityRole(const std::string& service_name, int vehicle) {
  std::string role = service_name;
  if (role.rfind("swarmtrack-", 0) == 0) role.erase(0, std::string("swarmtrack-").size());
  return transport::SecurityIdentity(role, vehicle);
}

namespace {
std::unique_ptr<transport::Transport> MakeTransportWith(const std::string& name, const ServiceArgs& args, int vehicles,
                                                        std::optional<transport::RadioEmulation> radio) {
  transport::TransportOptions o;
  o.radio = std::move(radio);
  if (vehicles > 0) {
    o.max_participants_per_host =
        std::max(o.max_participants_per_host, static_cast<std::uint32_t>(3 * vehicles + 1 + 16));
  }
  o.domain_id = args.domain;
  o.discovery = args.discovery;
  o.discovery_server = args.discovery_server;
  for (const auto& p : args.peers) o.peers.push_back(p);
  o.topic_prefix = args.prefix;
  o.name = name;
  if (!args.security_dir.empty()) {
    const std::string role = SecurityRole(name, args.vehicle);
    o.security = transport::SecurityOptions{
        .files = transport::SecurityFilesIn(args.security_dir, role, args.vendor),
        .writer_partition = args.vehicle >= 0 ? "v" + std::to_string(args.vehicle) : role,
        .bind_senders = true};
  }
  auto t = transport::MakeTransport(args.vendor, o);
  if (!t) {
    std::cerr << name << ": " << t.error().ToString() << "\n";
    return nullptr;
  }
  return std::move(t).value();
}
}  // namespace

std::unique_ptr<transport::Transport> MakeTransport(const std::string& name, const ServiceArgs& args,
                                                    const scenario::Scenario& sc) {
  return MakeTransportWith(name, args, sc.vehicles, RadioEmulationOf(args, sc));
}

std::unique_ptr<transport::Transport> MakeTransport(const std::string& name, const ServiceArgs& args, int vehicles) {
  return MakeTransportWith(name, args, vehicles, std::nullopt);
}

void InstallStopHandler() {
  InitStopSemaphore();
  struct sigaction sa {};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}
bool StopRequested() { return g_stop.load(); }
void WaitForStop() {
  InitStopSemaphore();
  while (!g_stop.load()) {
    if (sem_wait(&g_stop_posted) != 0) SWARMTRACK_CHECK(errno == EINTR, "sem_wait");
  }
  sem_post(&g_stop_posted);  // wake the next waiter too: one signal stops every WaitForStop
}

transport::Qos LockstepDataQos() { return transport::QosFor(transport::QosClass::kExchange); }

transport::Qos DeepReaderQos(transport::QosClass qos_class, std::int32_t depth) {
  transport::Qos q = transport::QosFor(qos_class);
  q.depth = depth;
  return q;
}

core::TimePoint StepDeadline(const ServiceArgs& args, double dt_s, double fraction) {
  const double s = fraction * (args.realtime ? dt_s : args.lease_s);
  return service::Now() + core::Seconds(s);
}

std::chrono::nanoseconds Remaining(core::TimePoint deadline) {
  const auto left = deadline - service::Now();
  return left.count() > 0 ? std::chrono::duration_cast<std::chrono::nanoseconds>(left) : std::chrono::nanoseconds(0);
}

bool WaitUntil(core::TimePoint deadline, const std::function<void(std::chrono::nanoseconds)>& poll,
               const std::function<bool()>& done) {
  return core::WaitUntil(core::SteadyClock::Instance(), deadline, poll, done, StopRequested);
}

std::string StepDoneTopic(transport::ProcessKind kind) { return protocol::topic::StepDone(static_cast<int>(kind)); }

std::string VehicleTopic(std::string_view base, VehicleId vehicle) {
  return protocol::topic::PerVehicle(base, vehicle);
}

std::string ToString(const ProcessId& p) {
  static const char* const kNames[] = {"world", "sensing", "estimator", "control", "launcher", "tool"};
  const auto k = static_cast<std::size_t>(p.kind);
  std::string s = k <= transport::kMaxProcessKind ? kNames[k] : "?";
  if (p.vehicle != protocol::kWorldSender) s += "-" + std::to_string(p.vehicle);
  return s;
}

Participant::Participant(transport::Transport& t, ProcessId id) : id_(id), run_clock_(t.run_clock()) {
  auto r = t.CreateReader<transport::ClockTickPacket>({.topic = std::nullopt, .qos = DeepReaderQos(transport::QosClass::kClock)});
  auto w = t.CreateWriter<transport::StepDonePacket>({.topic = StepDoneTopic(id.kind), .qos = std::nullopt});
  if (!r || !w) {
    error_ = !r ? r.error().ToString() : w.error().ToString();
    return;
  }
  ticks_ = std::move(r).value();
  done_ = std::move(w).value();
  ticks_->SetValidator([](const transport::ClockTickPacket& p, std::string* why) {
    if (p.header.sender != protocol::kWorldSender) return (*why = "tick not from the world", false);
    if (p.step_period_ns <= 0) return (*why = "step period not positive", false);
    return true;
  });
  ticks_->SetWriterCheck([this](const transport::ClockTickPacket& p, std::uint64_t writer, std::string* why) {
    if (clock_pin_.Check(p.header.sender, writer, 0) == protocol::WriterPin::Verdict::kForeign) {
      if (clock_pin_.foreign() <= 3)
        std::cerr << ToString(id_) << ": ignored a" << (p.stop ? " stop" : "") << " tick (step " << p.step
                  << ") with the world's id from another writer than the world's\n";
      return (*why = "tick not from the world's writer", false);
    }
    return true;
  });
  ok_ = true;
}

void Participant::SetHeartbeat(Heartbeat* h) {
  heartbeat_ = h;
  if (h != nullptr && ok_) {
    h->Count(*ticks_);
    h->Count(*done_);
  }
}

void Participant::Ready() { Done(kReadyStep, -1); }

std::vector<MatchCheck> Participant::Checks() { return {Writers("clock", *ticks_, 1), Readers("step_done", *done_, 1)}; }

std::optional<transport::ClockTickPacket> Participant::NextTick() {
  while (!stopped_ && !StopRequested()) {
    auto got = ticks_->WaitTake(std::chrono::milliseconds(100));
    // Until the first step, repeat "ready" once the world was heard: the world may have missed it
    // (it starts when it has heard every process, not after a fixed time).
    if (heard_world_ && !have_last_ && (!got.ok() || got.value().empty())) Ready();
    if (!got.ok()) continue;
    std::optional<transport::ClockTickPacket> best;
    for (auto& t : got.value()) {
      if (t.header.sender != protocol::kWorldSender || t.step_period_ns <= 0) continue;  // not from the world
      if (t.stop) {
        stopped_ = true;
        Done(kStopAckStep, -1);
        return std::nullopt;
      }
      if (t.step == kStandbyStep) {
        if (!heard_world_ && !have_last_) Ready();
        heard_world_ = true;
        continue;
      }
      heard_world_ = true;
      if (have_last_ && t.step <= last_step_) continue;
      if (!best || t.step > best->step) best = t;
    }
    if (best) {
      have_last_ = true;
      last_step_ = best->step;
      run_clock_->Set(best->sim_time_ns);  // the radio readers' delay runs on the step's time
      Trace(ToString(id_), "tick", best->step);
      return best;
    }
  }
  return std::nullopt;
}

void Participant::Done(std::uint64_t step, std::int64_t compute_ns) {
  transport::StepDonePacket d;
  d.header.sender = id_.vehicle;
  d.header.sequence = ++done_sequence_;
  d.vehicle = id_.vehicle;
  d.process = id_.kind;
  d.step = step;
  d.compute_ns = compute_ns;
  (void)done_->Write(d);
  if (heartbeat_ != nullptr) heartbeat_->SetLastStep(step);
  Trace(ToString(id_), "done", step);
}

bool WaitMatched(const std::string& name, const std::vector<MatchCheck>& checks, core::TimePoint deadline) {
  const auto t0 = service::Now();
  for (const auto& c : checks) {
    for (;;) {
      if (StopRequested()) return false;
      const auto left = Remaining(deadline);
      if (c.wait(std::min<std::chrono::nanoseconds>(left, std::chrono::milliseconds(200)))) break;
      if (service::Now() >= deadline) {
        std::cerr << name << ": discovery timeout: " << c.what << " matched " << c.matched() << " of " << c.wanted
                  << "\n";
        return false;
      }
    }
    std::cerr << name << ": " << c.what << " matched " << c.matched() << " after "
              << std::chrono::duration<double>(service::Now() - t0).count() << " s\n";
  }
  return true;
}

nlohmann::json CountersJson(const std::map<VehicleId, transport::LinkCounters>& c) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [sender, k] : c) {
    j[std::to_string(sender)] = {{"received", k.received},
                                 {"accepted", k.accepted},
                                 {"dropped_range", k.dropped_range},
                                 {"dropped_loss", k.dropped_loss},
                                 {"rejected", k.rejected},
                                 {"delayed", k.delayed},
                                 {"late", k.late},
                                 {"delay_mean_s", k.mean_delay_s()},
                                 {"delay_max_s", k.delay_max_s}};
  }
  return j;
}

transport::SetpointPacket EncodeSetpoint(const control::Setpoint& sp) {
  transport::SetpointPacket p;
  p.position = sp.position;
  p.velocity = sp.velocity;
  p.look_at = sp.look_at;
  return p;
}

bool DecodeSetpoint(const transport::SetpointPacket& p, control::Setpoint* sp) {
  if (!p.position.allFinite() || !p.velocity.allFinite() || !p.look_at.allFinite()) return false;
  if (p.position.cwiseAbs().maxCoeff() > 1e7 || p.velocity.norm() > 1e3 || p.look_at.cwiseAbs().maxCoeff() > 1e7) {
    return false;
  }
  sp->position = p.position;
  sp->velocity = p.velocity;
  sp->look_at = p.look_at;
  return true;
}

void Trace(const std::string& who, const char* what, std::uint64_t step) {
  static const bool enabled = [] {
    const char* v = std::getenv("SWARMTRACK_TRACE");
    return v != nullptr && v[0] == '1';
  }();
  if (!enabled) return;
  const auto us = std::chrono::duration_cast<std::chrono::microseconds>(service::Now().time_since_epoch()).count();
  std::fprintf(stderr, "TRACE %lld %s %s %llu\n", static_cast<long long>(us), who.c_str(), what,
               static_cast<unsigned long long>(step));
}

int BoundTeardown(const std::string& name, int exit_code, std::chrono::seconds limit) {
  std::cout.flush();
  std::cerr.flush();
  std::thread([name, exit_code, limit] {
    core::SteadyClock::Instance().SleepFor(limit);
    std::fprintf(stderr,
                 "%s: teardown (endpoints, DDS participant) did not end within %lld s: exiting with status %d\n",
                 name.c_str(), static_cast<long long>(limit.count()), exit_code);
    std::fflush(stderr);
    std::_Exit(exit_code);
  }).detach();
  return exit_code;
}

void WriteRunFile(const ServiceArgs& args, const std::string& file, const std::string& text) {
  if (args.run_dir.empty()) return;
  std::ofstream out(args.run_dir + "/" + file);
  out << text;
}

std::string SetupError(const Endpoints& endpoints, const Participant& lockstep,
                       const std::optional<NetworkRange>& network_range) {
  if (!endpoints.ok()) return endpoints.error();
  if (!lockstep.ok()) return lockstep.error();
  if (network_range && !network_range->ok()) return network_range->error();
  return {};
}

NetworkRange::NetworkRange(transport::Transport& t, VehicleId self, double range_m) : self_(self), range_m_(range_m) {
  Endpoints endpoints(t);
  reader_ = endpoints.Reader<transport::GroundTruthPacket>();
  error_ = endpoints.error();
  if (!reader_) return;
  reader_->SetValidator([](const transport::GroundTruthPacket& p, std::string* why) {
    if (p.header.sender != protocol::kWorldSender) return (*why = "not from the world", false);
    if (p.vehicle_count > transport::kMaxTruthVehicles) return (*why = "bad vehicle count", false);
    for (std::size_t i = 0; i < p.vehicle_count; ++i) {
      if (!p.vehicles[i].position.allFinite()) return (*why = "vehicle position not finite", false);
    }
    return true;
  });
}

MatchCheck NetworkRange::Check() { return Writers("ground_truth", *reader_, 1); }

bool NetworkRange::Update(std::uint64_t k, core::TimePoint deadline) {
  std::optional<transport::GroundTruthPacket> truth;
  if (early_ && early_->step == k) truth = early_;
  if (early_ && early_->step <= k) early_.reset();
  WaitUntil(
      deadline,
      [&](std::chrono::nanoseconds t) {
        auto got = reader_->WaitTake(t);
        if (!got.ok()) return;
        for (auto& p : got.value()) {
          if (p.step == k) truth = p;
          if (p.step > k) early_ = p;
        }
      },
      [&] { return truth.has_value(); });
  if (!truth || self_ >= truth->vehicle_count) {
    reach_.clear();
    return false;
  }
  reach_.assign(truth->vehicle_count, 0);
  const Vec3& own = truth->vehicles[self_].position;
  for (std::size_t j = 0; j < truth->vehicle_count; ++j) {
    reach_[j] = transport::RadioRange::Within(own, truth->vehicles[j].position, range_m_) ? 1 : 0;
  }
  return true;
}

}  // namespace swarmtrack::service
