// swarmtrack record --domain D [--prefix P] [--dds fastdds|cyclonedds] (--vehicles N | --scenario F [--set k=v]...)
//                   [--chameleon-cameras C]
//                   [--compression zstd|lz4|none] [--stats FILE] [--discovery ...] [--foxglove PORT] [OUT.mcap]
// A DDS participant that records every topic of a running bearing-only swarm into an MCAP file:
// each sample as its Protobuf mirror (swarmtrack.wire.*) on "/<topic>" (the topic without the run's
// prefix), with the writer's source timestamp as publish time and the simulation time as log time,
// plus (with --scenario) the derived channels of `simulate --record` (/scene, /tf, /metrics, ...).
// Each reader is reliable where the topic is reliable and keeps every sample (keep-all); per DDS
// writer the header sequence numbers are checked and every gap is counted as missed.
// With the world started with --recorder (launch --record does that) the recorder is one more
// lockstep participant: the world waits for it at start-up and at every step, so it can never fall
// so far behind that a writer's keep-last history drops a sample before it was delivered.
// With --scenario of a videography scenario (a file with `shots`) it records that flight's topics
// instead (record_videography.cc: the assignment, targets and trajectories plus the channels of
// `simulate --record` of a videography scenario).
// With --foxglove PORT the same channels are also served live (Foxglove WebSocket protocol), with or
// without a file: the live view of a distributed run (`launch --foxglove`).

#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "commands.h"
#include "live_view.h"
#include "record_videography.h"
#include "swarmtrack/msg/Estimation.pb.h"
#include "swarmtrack/msg/System.pb.h"
#include "swarmtrack/msg/Vehicle.pb.h"
#include "swarmtrack/protocol/topic_names.h"
#include "swarmtrack/recording/run_recorder.h"
#include "swarmtrack/recording/wire_proto.h"
#include "swarmtrack/report/report.h"
#include "swarmtrack/scenario/scenario.h"
#include "swarmtrack/service/service.h"
#include "swarmtrack/transport/transport.h"
#include "swarmtrack/videography/scenario.h"
#include "wire_messages.h"

namespace swarmtrack::cli {
namespace {

using transport::ClockTickPacket;
using transport::GroundTruthPacket;
using transport::HeartbeatPacket;
using transport::ProcessKind;
using transport::SetpointPacket;
using transport::StepDonePacket;

/// Per DDS writer of one topic: what its header sequence numbers say about what we missed.
struct WriterCount {
  VehicleId sender = kInvalidVehicle;
  std::uint64_t received = 0;
  std::uint64_t first_sequence = 0;
  std::uint64_t last_sequence = 0;
  std::uint64_t missed = 0;        ///< gaps between the first and the last sequence seen
  std::uint64_t out_of_order = 0;  ///< a sequence not above the last one (duplicate or late)
};

/// What the recorder does with one sample besides writing it (the derived channels, the clock).
struct Hooks {
  std::function<void(const GroundTruthPacket&)> truth;
  std::function<void(const protocol::TargetEstimatePacket&)> estimate;
  std::function<void(const protocol::ConsensusPacket&)> consensus;
  std::function<void(const ClockTickPacket&)> tick;
  std::function<void(const StepDonePacket&)> done;
};

class TopicRecorder {
 public:
  virtual ~TopicRecorder() = default;
  /// Takes every sample there is and writes it. Returns the number taken.
  virtual std::size_t Drain(recording::RunRecorder& rec, std::uint64_t log_time_ns, bool use_stamps) = 0;
  virtual std::size_t Matched() = 0;
  virtual bool Wait(std::chrono::nanoseconds t) = 0;
  std::string topic;  ///< without the run's prefix
  std::size_t expected_writers = 0;
  bool reliable = true;
  std::map<std::uint64_t, WriterCount> writers;
  std::uint64_t rejected = 0;
};

template <typename T>
class TypedRecorder final : public TopicRecorder {
 public:
  TypedRecorder(std::unique_ptr<transport::Reader<T>> reader, std::string dds_topic, const transport::Qos& qos,
                const Hooks* hooks)
      : reader_(std::move(reader)), hooks_(hooks) {
    meta_ = {{"dds_topic", std::move(dds_topic)},
             {"reliability", qos.reliability == transport::Reliability::kReliable ? "reliable" : "best_effort"},
             {"durability", qos.durability == transport::Durability::kTransientLocal ? "transient_local" : "volatile"}};
    reliable = qos.reliability == transport::Reliability::kReliable;
  }
  std::size_t Drain(recording::RunRecorder& rec, std::uint64_t log_time_ns, bool use_stamps) override {
    std::vector<transport::detail::SampleMeta> meta;
    auto got = reader_->TakeWithMeta(&meta);
    if (!got.ok()) return 0;
    rejected = reader_->Total().rejected;
    const std::string channel = "/" + topic;
    for (std::size_t i = 0; i < got.value().size(); ++i) {
      const T& s = got.value()[i];
      const auto m = i < meta.size() ? meta[i] : transport::detail::SampleMeta{};
      Count(s, m.writer);
      if constexpr (std::is_same_v<T, ClockTickPacket>) {
        if (hooks_->tick) hooks_->tick(s);
        if (s.step != service::kStandbyStep && !s.stop)
          log_time_ns = static_cast<std::uint64_t>(std::max<std::int64_t>(0, s.sim_time_ns));
      }
      typename ProtoOf<T>::Type p;
      AnyToProto(s, &p);
      // In lockstep every data sample is stamped with the simulation time of its step: the time
      // base of the derived channels and of `simulate --record`.
      const std::uint64_t t =
          use_stamps && s.header.stamp_ns > 0 ? static_cast<std::uint64_t>(s.header.stamp_ns) : log_time_ns;
      rec.PutWire(channel, ProtoOf<T>::Type::descriptor(), p.SerializeAsString(), t,
                  m.source_timestamp_ns > 0 ? static_cast<std::uint64_t>(m.source_timestamp_ns) : 0, meta_);
      if constexpr (std::is_same_v<T, GroundTruthPacket>) {
        if (hooks_->truth) hooks_->truth(s);
      } else if constexpr (std::is_same_v<T, protocol::TargetEstimatePacket>) {
        if (hooks_->estimate) hooks_->estimate(s);
      } else if constexpr (std::is_same_v<T, protocol::ConsensusPacket>) {
        if (hooks_->consensus) hooks_->consensus(s);
      } else if constexpr (std::is_same_v<T, StepDonePacket>) {
        if (hooks_->done) hooks_->done(s);
      }
    }
    return got.value().size();
  }
  std::size_t Matched() override {
    auto m = reader_->MatchedWriters();
    return m.ok() ? m.value() : 0;
  }
  bool Wait(std::chrono::nanoseconds t) override {
    auto w = reader_->Wait(t);
    return w.ok() && w.value();
  }

 private:
  void Count(const T& s, std::uint64_t writer) {
    WriterCount& c = writers[writer];
    const std::uint64_t q = s.header.sequence;
    c.sender = s.header.sender;
    if (c.received++ == 0) {
      c.first_sequence = q;
      c.last_sequence = q;
      return;
    }
    if (q <= c.last_sequence) {
      ++c.out_of_order;
      return;
    }
    c.missed += q - c.last_sequence - 1;
    c.last_sequence = q;
  }

  std::unique_ptr<transport::Reader<T>> reader_;
  const Hooks* hooks_;
  std::map<std::string, std::string> meta_;
};

/// The recorder's reader QoS for a topic whose writers use `writer_qos`: the same reliability and
/// durability (so it matches exactly those writers and gets what they keep for late joiners) and
/// keep-all, so nothing that arrived is pushed out before it is taken.
transport::Qos RecorderQos(transport::Qos writer_qos) {
  writer_qos.history = transport::History::kKeepAll;
  return writer_qos;
}

// The services' own topic names and QoS: the recorder matches exactly what they write.
using service::LockstepDataQos;
using service::SharedEstimateQos;
using service::StepDoneTopic;
using service::VehicleTopic;

}  // namespace

int RunRecord(int argc, char** argv) {
  CLI::App app{"Record every topic of a running swarm (a DDS participant) into an MCAP file.", "swarmtrack record"};
  std::string out_path;
  std::string dds = "fastdds";
  int domain = -1;
  std::string prefix;
  int vehicles = 0;
  std::string scenario_path;
  std::vector<std::string> sets;
  std::string compression = "zstd";
  std::string stats_path;
  std::string discovery = "unicast";
  std::string discovery_server;
  std::vector<std::string> peers;
  std::string command = "record";
  std::string security_dir;
  double ready_timeout_s = 120.0;
  app.add_option("out", out_path, "MCAP file to write (optional with --foxglove)");
  app.add_option("--domain", domain, "DDS domain id of the swarm")->required()->check(CLI::Range(0, 232));
  app.add_option("--prefix", prefix, "topic prefix of the swarm's run (launch --prefix)");
  app.add_option("--dds", dds, "fastdds | cyclonedds: the recorder's own vendor (it records either)");
  int chameleon_cameras = 0;
  app.add_option("--chameleon-cameras", chameleon_cameras,
                 "also record the chameleon services' topics (services/chameleon_*): each vehicle's camera/gimbal "
                 "states on C tracking cameras, its setpoints and the chameleon vehicle states")
      ->check(CLI::Range(0, 16));
  app.add_option("--vehicles", vehicles, "vehicles of the swarm (per-vehicle topics); default: the scenario's")
      ->check(CLI::Range(1, static_cast<int>(transport::kMaxTruthVehicles)));
  app.add_option("--scenario", scenario_path,
                 "the swarm's scenario: written to /run_info (so `swarmtrack report` works) and used for the derived "
                 "channels (/scene, /tf, /metrics, ...)");
  app.add_option("--set", sets, "the swarm's scenario overrides, key=value");
  app.add_option("--compression", compression, "zstd | lz4 | none (default zstd)");
  app.add_option("--stats", stats_path, "write per-topic, per-writer counts (received, missed) as JSON to FILE");
  app.add_option("--discovery", discovery, "unicast | multicast | server");
  app.add_option("--discovery-server", discovery_server, "--discovery server: A.B.C.D:PORT");
  app.add_option("--dds-peers", peers, "unicast discovery peers on other hosts")->delimiter(',');
  app.add_option("--ready-timeout", ready_timeout_s,
                 "seconds to wait for every expected writer before announcing "
                 "ready to a world started with --recorder (default 120)")
      ->check(CLI::Range(0.1, 3600.0));
  app.add_option("--security", security_dir,
                 "DDS Security: a directory made by 'swarmtrack security init'; the recorder's identity `recorder` "
                 "may read every topic and write only its own lockstep acknowledgement");
  app.add_option("--command", command, "what /run_info names as the recording's source (default record)");
  double duration_s = 0.0;
  int trial = 0;
  app.add_option("--duration", duration_s,
                 "videography scenarios: the world's --duration (S seconds of the lap; 0: all of it), for /run_info")
      ->check(CLI::Range(0.0, 1e6));
  app.add_option("--trial", trial, "videography scenarios: the world's --trial, for /run_info")
      ->check(CLI::Range(0, 1000000));
  LiveViewOptions live_view;
  AddLiveViewOptions(app, &live_view, /*with_wait=*/true);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (out_path.empty() && !live_view.enabled()) {
    std::cerr << "swarmtrack record: give OUT.mcap, --foxglove PORT or both\n";
    return 2;
  }
  transport::TransportOptions topts;
  const std::optional<transport::Vendor> parsed_vendor = transport::ParseVendor(dds);
  if (!parsed_vendor || *parsed_vendor == transport::Vendor::kInProcess) {
    std::cerr << "swarmtrack record: --dds: expected fastdds or cyclonedds, got '" << dds << "'\n";
    return 2;
  }
  const transport::Vendor vendor = *parsed_vendor;
  if (!transport::ParseDiscovery(discovery, &topts.discovery)) {
    std::cerr << "swarmtrack record: --discovery: expected unicast, multicast or server, got '" << discovery << "'\n";
    return 2;
  }
  recording::WriterOptions wopts;
  if (!recording::ParseCompression(compression, &wopts.compression)) {
    std::cerr << "swarmtrack record: --compression: expected zstd, lz4 or none, got '" << compression << "'\n";
    return 2;
  }
  if (!std::isfinite(ready_timeout_s)) {
    std::cerr << "swarmtrack record: --ready-timeout: expected seconds in [0.1, 3600]\n";
    return 2;
  }
  if (!scenario_path.empty() && videography::IsVideographyScenarioFile(scenario_path)) {
    // A videography flight (services/videography): its own topics and derived channels.
    VideographyRecordArgs v;
    v.out_path = out_path;
    v.scenario_path = scenario_path;
    v.sets = sets;
    v.command = command;
    v.stats_path = stats_path;
    v.trial = trial;
    v.duration_s = duration_s;
    v.ready_timeout_s = ready_timeout_s;
    v.viewer_wait_s = live_view.wait_s;
    v.vendor = vendor;
    v.writer = wopts;
    topts.domain_id = static_cast<std::uint32_t>(domain);
    topts.topic_prefix = prefix;
    topts.discovery_server = discovery_server;
    for (const auto& p : peers) topts.peers.push_back(p);
    if (!security_dir.empty()) {
      if (topts.discovery == transport::Discovery::kServer) {
        std::cerr << "swarmtrack record: --security with --discovery server is not supported\n";
        return 2;
      }
      topts.security = transport::SecurityOptions{
          .files = transport::SecurityFilesIn(security_dir, "recorder", vendor), .writer_partition = "recorder"};
    }
    v.transport = topts;
    std::unique_ptr<live::FoxgloveServer> server;
    if (live_view.enabled()) {
      live_view.flush_timeout_s = 1.0;  // launch kills the recorder 5 s after SIGTERM
      server = StartLiveView("record", live_view);
      if (!server) return 1;
      v.server = server.get();
    }
    return RunRecordVideography(v);
  }
  if (duration_s > 0.0 || trial != 0) {
    std::cerr << "swarmtrack record: --duration and --trial are for videography scenarios\n";
    return 2;
  }
  scenario::Scenario sc;
  recording::RunInfo info;
  info.command = command;
  if (!scenario_path.empty()) {
    auto loaded = scenario::LoadScenarioWithSets(scenario_path, sets);
    if (!loaded) {
      for (const auto& e : loaded.error().Lines()) std::cerr << "error: " << e << "\n";
      return 2;
    }
    sc = std::move(loaded).value();
    std::ifstream in(scenario_path);
    std::stringstream text;
    text << in.rdbuf();
    info.scenario_path = scenario_path;
    info.scenario_toml = text.str();
    info.sets = sets;
    info.seed = sc.seed;
    if (vehicles > 0 && vehicles != sc.vehicles) {
      std::cerr << "swarmtrack record: --vehicles " << vehicles << " but the scenario has " << sc.vehicles << "\n";
      return 2;
    }
    vehicles = sc.vehicles;
  } else if (!sets.empty()) {
    std::cerr << "swarmtrack record: --set needs --scenario\n";
    return 2;
  } else if (vehicles <= 0) {
    std::cerr << "swarmtrack record: give --vehicles N or --scenario FILE (the per-vehicle topics depend on it)\n";
    return 2;
  } else {
    sc.vehicles = vehicles;
    sc.name = "recorded swarm";
  }
  if (vehicles > static_cast<int>(transport::kMaxTruthVehicles)) {
    std::cerr << "swarmtrack record: at most " << transport::kMaxTruthVehicles << " vehicles (got " << vehicles
              << ")\n";
    return 2;
  }
  const bool derived = !scenario_path.empty();
  topts.domain_id = static_cast<std::uint32_t>(domain);
  topts.topic_prefix = prefix;
  topts.discovery_server = discovery_server;
  if (!security_dir.empty()) {
    if (topts.discovery == transport::Discovery::kServer) {
      std::cerr << "swarmtrack record: --security with --discovery server is not supported (use unicast or "
                   "multicast)\n";
      return 2;
    }
    // MakeTransport checks every file first and names the one that is wrong.
    topts.security = transport::SecurityOptions{.files = transport::SecurityFilesIn(security_dir, "recorder", vendor),
                                                .writer_partition = "recorder"};
  }
  for (const auto& p : peers) topts.peers.push_back(p);
  // As the services size it: 3 n + 1 swarm processes plus 16 tools per host.
  topts.max_participants_per_host =
      std::max(topts.max_participants_per_host, static_cast<std::uint32_t>(3 * vehicles + 17));
  topts.name = "swarmtrack-record";
  service::InstallStopHandler();
  auto made = transport::MakeTransport(vendor, topts);
  if (!made) {
    std::cerr << "swarmtrack record: " << made.error().ToString() << "\n";
    return 1;
  }
  std::unique_ptr<transport::Transport> t = std::move(made).value();

  recording::RunRecorder rec;
  rec.SetWireChannels(false);
  std::string why;
  // The file, the live view or both, fed by the same calls (the same channels and schemas).
  std::vector<recording::MessageSink*> sinks;
  recording::McapWriter file;
  if (!out_path.empty()) {
    if (const core::Status opened = file.Open(out_path, wopts); !opened.ok()) {
      std::cerr << "swarmtrack record: " << opened.error().message << "\n";
      return 1;
    }
    sinks.push_back(&file);
  }
  std::unique_ptr<live::FoxgloveServer> server;
  if (live_view.enabled()) {
    // launch stops the recorder with SIGTERM and kills it 5 s later: the file is closed first
    // (TeeSink order) and the viewers get at most 1 s more.
    live_view.flush_timeout_s = 1.0;
    server = StartLiveView("record", live_view);
    if (!server) return 1;
    sinks.push_back(server.get());
  }
  recording::TeeSink tee(sinks);
  if (const core::Status opened =
          rec.Open(sinks.size() > 1 ? static_cast<recording::MessageSink*>(&tee) : sinks.front(), sc, info);
      !opened.ok()) {
    std::cerr << "swarmtrack record: " << opened.error().message << "\n";
    return 1;
  }

  // Derived channels: a step opens with its ground truth and closes with the next one (or the end).
  const auto n = static_cast<std::size_t>(vehicles);
  bool step_open = false;
  std::uint64_t step = 0;
  std::uint64_t steps_seen = 0;
  std::vector<Vec3> truth_positions(n, Vec3::Constant(kNaN));
  Hooks hooks;
  std::uint64_t tick_step = ~std::uint64_t{0};  // newest step tick
  bool stop_tick = false;
  bool standby = false;
  bool realtime = false;
  std::map<std::uint64_t, std::set<std::pair<VehicleId, int>>> done_by_step;
  hooks.tick = [&](const ClockTickPacket& p) {
    if (p.header.sender != protocol::kWorldSender) return;
    realtime = p.realtime;
    if (p.stop)
      stop_tick = true;
    else if (p.step == service::kStandbyStep)
      standby = true;
    else if (tick_step == ~std::uint64_t{0} || p.step > tick_step)
      tick_step = p.step;
  };
  hooks.done = [&](const StepDonePacket& p) {
    if (p.vehicle < n) done_by_step[p.step].insert({p.vehicle, static_cast<int>(p.process)});
  };
  if (derived) {
    hooks.truth = [&](const GroundTruthPacket& g) {
      if (g.target_count < 1 || g.vehicle_count > g.vehicles.size()) return;
      if (step_open) rec.OnStepEnd(step);
      step = g.step;
      step_open = true;
      ++steps_seen;
      target::TargetState target;
      target.position = g.targets[0].position;
      target.velocity = g.targets[0].velocity;
      std::vector<sim::VehicleTruthView> views;
      for (std::size_t i = 0; i < g.vehicle_count; ++i) {
        sim::VehicleTruthView v;
        v.id = g.vehicles[i].vehicle;
        v.position = g.vehicles[i].position;
        v.velocity = g.vehicles[i].velocity;
        v.camera_yaw_rad = g.vehicles[i].yaw_rad;
        if (v.id < n) truth_positions[v.id] = v.position;
        views.push_back(v);
      }
      rec.OnStepBegin(g.step, g.sim_time_s, target, views);
    };
    hooks.estimate = [&](const protocol::TargetEstimatePacket& p) {
      if (p.target != 0 || p.header.sender >= n) return;
      estimation::TargetEstimate e;
      e.valid = p.valid;
      e.stage = p.stage;
      e.position = p.position;
      e.velocity = p.velocity;
      e.covariance = p.covariance;
      rec.OnEstimate(p.header.sender, e);
    };
    // The links a consensus packet could be heard on: every vehicle within radio range of where it
    // was sent from (emulated loss is the receivers' and not seen here).
    hooks.consensus = [&](const protocol::ConsensusPacket& p) {
      if (p.header.sender >= n || !p.sender_position.allFinite()) return;
      for (std::size_t j = 0; j < n; ++j) {
        if (j == p.header.sender || !truth_positions[j].allFinite()) continue;
        if ((truth_positions[j] - p.sender_position).norm() <= sc.radio.range_m) {
          rec.OnDelivered(sim::Channel::kConsensus, p.header.sender, static_cast<VehicleId>(j));
        }
      }
    };
  }

  // Every topic of a bearing-only swarm (services/*/main.cc), with the writers' QoS.
  using transport::MessageTraits;
  std::vector<std::unique_ptr<TopicRecorder>> topics;
  bool endpoints_ok = true;
  // Only the shared estimate topic feeds the derived channels (the per-vehicle copies are the same
  // samples).
  Hooks per_vehicle_hooks = hooks;
  per_vehicle_hooks.estimate = nullptr;
  auto add = [&]<typename T>(std::type_identity<T>, const std::string& topic, transport::Qos writer_qos,
                             std::size_t expected, const Hooks* h) {
    const transport::Qos q = RecorderQos(writer_qos);
    auto r = t->CreateReader<T>({.topic = topic, .qos = q, .ignore_own_participant = true});
    if (!r) {
      std::cerr << "swarmtrack record: " << topic << ": " << r.error().ToString() << "\n";
      endpoints_ok = false;
      return;
    }
    auto rec_topic = std::make_unique<TypedRecorder<T>>(std::move(r).value(), prefix + topic, q, h);
    rec_topic->topic = topic;
    rec_topic->expected_writers = expected;
    topics.push_back(std::move(rec_topic));
  };
  const transport::Qos data = LockstepDataQos();
  // The clock first: a step's tick is taken before the data of that step in each pass.
  add(std::type_identity<ClockTickPacket>{}, std::string(MessageTraits<ClockTickPacket>::kTopic),
      transport::QosFor(transport::QosClass::kClock), 1, &hooks);
  add(std::type_identity<GroundTruthPacket>{}, std::string(MessageTraits<GroundTruthPacket>::kTopic),
      transport::QosFor(transport::QosClass::kExchange), 1, &hooks);
  add(std::type_identity<protocol::VehicleStatePacket>{},
      std::string(MessageTraits<protocol::VehicleStatePacket>::kTopic), data, n, &hooks);
  for (std::size_t i = 0; i < n; ++i) {
    add(std::type_identity<protocol::ObservationPacket>{},
        VehicleTopic(MessageTraits<protocol::ObservationPacket>::kTopic, static_cast<VehicleId>(i)),
        transport::QosFor(transport::QosClass::kExchange), 1, &hooks);
  }
  add(std::type_identity<protocol::ConsensusPacket>{}, std::string(MessageTraits<protocol::ConsensusPacket>::kTopic),
      transport::QosFor(transport::QosClass::kExchange), n, &hooks);
  for (std::size_t i = 0; i < n; ++i) {
    add(std::type_identity<protocol::TargetEstimatePacket>{},
        VehicleTopic(MessageTraits<protocol::TargetEstimatePacket>::kTopic, static_cast<VehicleId>(i)),
        transport::QosFor(transport::QosClass::kExchange), 1, &per_vehicle_hooks);
  }
  // The shared estimate topic carries the same estimates for every vehicle: the derived channels
  // and `swarmtrack report` read it (/swarmtrack/target_estimate, as in `simulate --record`).
  add(std::type_identity<protocol::TargetEstimatePacket>{},
      std::string(MessageTraits<protocol::TargetEstimatePacket>::kTopic), SharedEstimateQos(), n, &hooks);
  add(std::type_identity<SetpointPacket>{}, std::string(MessageTraits<SetpointPacket>::kTopic),
      transport::QosFor(transport::QosClass::kCommand), n, &hooks);
  // The flying chameleons' own topics (common/chameleon/wire.h says what they carry): per vehicle its tracking cameras'
  // gimbal states and its setpoints, and the shared chameleon vehicle-state topic. No writer is
  // expected (a bearing-only swarm has none).
  for (std::size_t i = 0; i < n && chameleon_cameras > 0; ++i) {
    for (int c = 0; c < chameleon_cameras; ++c) {
      add(std::type_identity<protocol::ObservationPacket>{},
          protocol::topic::ChameleonCamera(i, static_cast<std::size_t>(c)),
          transport::QosFor(MessageTraits<protocol::ObservationPacket>::kQosClass), 0, &per_vehicle_hooks);
    }
    add(std::type_identity<SetpointPacket>{}, protocol::topic::ChameleonSetpoint(i), data, 0, &per_vehicle_hooks);
  }
  if (chameleon_cameras > 0) {
    add(std::type_identity<protocol::VehicleStatePacket>{}, std::string(protocol::topic::kChameleonVehicleState),
        transport::QosFor(MessageTraits<protocol::VehicleStatePacket>::kQosClass), 0, &per_vehicle_hooks);
  }
  for (auto k : {ProcessKind::kSensing, ProcessKind::kEstimator, ProcessKind::kControl}) {
    add(std::type_identity<StepDonePacket>{}, StepDoneTopic(k), transport::QosFor(transport::QosClass::kClock), n,
        &hooks);
  }
  add(std::type_identity<HeartbeatPacket>{}, std::string(MessageTraits<HeartbeatPacket>::kTopic),
      transport::QosFor(transport::QosClass::kState), 0, &hooks);
  if (!endpoints_ok) return 1;

  // The recorder's own lockstep acknowledgements (read by a world started with --recorder). With
  // --security the identity `recorder` may publish this topic and nothing else.
  std::unique_ptr<transport::Writer<StepDonePacket>> done_w;
  {
    auto w = t->CreateWriter<StepDonePacket>({.topic = StepDoneTopic(ProcessKind::kTool), .qos = std::nullopt});
    if (!w) {
      std::cerr << "swarmtrack record: " << w.error().ToString()
                << (security_dir.empty() ? ""
                                         : " (the recorder identity's permissions must grant " +
                                               StepDoneTopic(ProcessKind::kTool) +
                                               ": a directory made by an older `security init`? run it again)")
                << "\n";
      return 1;
    }
    done_w = std::move(w).value();
  }
  std::uint64_t done_sequence = 0;
  auto announce = [&](std::uint64_t s) {
    if (!done_w) return;
    StepDonePacket d;
    d.header.sender = protocol::kWorldSender;
    d.header.sequence = ++done_sequence;
    d.vehicle = protocol::kWorldSender;
    d.process = ProcessKind::kTool;
    d.step = s;
    (void)done_w->Write(d);
  };

  std::cerr << "swarmtrack record: recording domain " << domain << ", prefix '" << prefix << "', " << vehicles
            << " vehicles, " << topics.size() << " topics -> " << (out_path.empty() ? "live view only" : out_path)
            << "\n";
  const auto started = service::Now();
  const auto ready_deadline = started + core::Seconds(ready_timeout_s);
  bool ready = false;
  const auto viewer_deadline = started + core::Seconds(live_view.wait_s);
  if (server && live_view.wait_s > 0.0) {
    std::cerr << "swarmtrack record: waiting up to " << live_view.wait_s << " s for a viewer to subscribe" << std::endl;
  }
  auto next_ready = service::Now();
  std::uint64_t acked = ~std::uint64_t{0};
  auto stop_seen_at = core::TimePoint::max();
  auto signal_at = core::TimePoint::max();
  auto last_data = service::Now();
  std::uint64_t log_time_ns = 0;
  std::uint64_t total = 0;
  // Acknowledgements a step needs before the recorder acknowledges it: every process at first, then
  // as many as acknowledged the previous step (a dropped process does not stall the recorder).
  std::size_t expected_done = 3 * n;
  for (;;) {
    std::size_t got = 0;
    for (std::size_t i = 0; i < topics.size(); ++i) {
      got += topics[i]->Drain(rec, log_time_ns, !realtime);
      if (tick_step != ~std::uint64_t{0}) {
        log_time_ns = static_cast<std::uint64_t>(std::llround(static_cast<double>(tick_step) * sc.dt_s * 1e9));
      }
    }
    total += got;
    const auto now = service::Now();
    if (got > 0) last_data = now;
    if (!ready) {
      bool all = true;
      for (const auto& tr : topics) all = all && tr->Matched() >= tr->expected_writers;
      // --foxglove-wait: not ready (the world does not start) until a viewer subscribed, within
      // the wait and the ready timeout (and the world's own start-up timeout).
      const bool viewer = !server || live_view.wait_s <= 0.0 || now >= viewer_deadline ||
                          server->WaitForSubscriber(std::chrono::milliseconds(0));
      if ((all && standby && viewer) || now >= ready_deadline) {
        if (!all) std::cerr << "swarmtrack record: not every expected writer matched; announcing ready anyway\n";
        ready = true;
      }
    }
    // Ready until the first step tick (repeated: the world may match this writer late), then one
    // acknowledgement per step once every process's own acknowledgement of it has been recorded.
    if (ready && tick_step == ~std::uint64_t{0} && now >= next_ready) {
      announce(service::kReadyStep);
      next_ready = now + std::chrono::milliseconds(500);
    }
    if (tick_step != ~std::uint64_t{0} && acked != tick_step) {
      if (done_by_step[tick_step].size() >= expected_done || stop_tick) {
        announce(tick_step);
        acked = tick_step;
        expected_done = std::max<std::size_t>(1, std::min(expected_done, done_by_step[tick_step].size()));
        done_by_step.erase(done_by_step.begin(), done_by_step.upper_bound(tick_step));
      }
    }
    if (stop_tick && stop_seen_at == core::TimePoint::max()) {
      stop_seen_at = now;
      announce(service::kStopAckStep);
    }
    if (service::StopRequested() && signal_at == core::TimePoint::max()) signal_at = now;
    // After the stop tick or a signal: what is still in flight (the last step's samples) is taken
    // until nothing came for 300 ms, at most 3 s.
    const auto end_from = std::min(stop_seen_at, signal_at);
    if (end_from != core::TimePoint::max() &&
        ((now - last_data > std::chrono::milliseconds(300) && now - end_from > std::chrono::milliseconds(300)) ||
         now - end_from > std::chrono::seconds(3))) {
      break;
    }
    if (got == 0) {
      // Block on the topic that closes a step (the controls' acknowledgements), bounded so that
      // the other topics are drained at least every 5 ms.
      (void)topics[topics.size() - 2]->Wait(std::chrono::milliseconds(5));
    }
  }
  if (derived && step_open) rec.OnStepEnd(step);
  const double wall_s = std::chrono::duration<double>(service::Now() - started).count();
  // Per-writer counts: the evidence that nothing was lost.
  nlohmann::json stats;
  std::uint64_t missed_total = 0;
  std::uint64_t late_start_total = 0;
  stats["topics"] = nlohmann::json::array();
  for (const auto& tr : topics) {
    nlohmann::json tj{{"topic", tr->topic},
                      {"reliable", tr->reliable},
                      {"rejected", tr->rejected},
                      {"writers", nlohmann::json::array()}};
    for (const auto& [id, c] : tr->writers) {
      const std::uint64_t before_first = c.first_sequence > 0 ? c.first_sequence - 1 : 0;
      missed_total += c.missed;
      late_start_total += before_first;
      tj["writers"].push_back({{"sender", c.sender},
                               {"received", c.received},
                               {"first_sequence", c.first_sequence},
                               {"last_sequence", c.last_sequence},
                               {"missed", c.missed},
                               {"missed_before_first", before_first},
                               {"out_of_order", c.out_of_order}});
    }
    stats["topics"].push_back(tj);
  }
  stats["messages"] = total;
  stats["missed"] = missed_total;
  stats["missed_before_first"] = late_start_total;
  stats["steps"] = steps_seen;
  stats["wall_s"] = wall_s;
  stats["stop_tick"] = stop_tick;
  // The recorder's own CPU (user + system), for its share of a swarm's CPU.
  rusage ru{};
  if (getrusage(RUSAGE_SELF, &ru) == 0) {
    stats["cpu_s"] = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
                     1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
  }
  std::error_code size_ec;
  stats["file_bytes"] = 0;
  nlohmann::json end{
      {"recorder", {{"messages", total}, {"missed", missed_total}, {"missed_before_first", late_start_total}}}};
  rec.EndRun(steps_seen, wall_s, end.dump());
  if (const core::Status closed = rec.Close(); !closed.ok()) {
    std::cerr << "swarmtrack record: " << closed.error().message << "\n";
    return 1;
  }
  std::cerr << "swarmtrack record: " << total << " messages, " << steps_seen << " steps, missed " << missed_total
            << " (before the first sample of a writer: " << late_start_total << "), "
            << (out_path.empty() ? "no file" : out_path) << "\n";
  if (server) {
    const live::ServerStats ls = server->stats();
    stats["live_view"] = {{"messages_sent", ls.messages_sent},
                          {"bytes_sent", ls.bytes_sent},
                          {"messages_dropped", ls.messages_dropped},
                          {"clients", ls.clients_connected}};
  }
  if (!out_path.empty()) {
    const auto bytes = std::filesystem::file_size(out_path, size_ec);
    if (!size_ec) stats["file_bytes"] = bytes;
  }
  if (!stats_path.empty()) {
    if (const core::Status written = report::WriteJsonFile(stats_path, stats); !written.ok()) {
      std::cerr << "swarmtrack record: " << written.error().message << "\n";
      return 1;
    }
  }
  return 0;
}

}  // namespace swarmtrack::cli
