// swarmtrack replay FILE.mcap [--rate X | --fast] [--topics T,...] [--lockstep KINDS] [--dds V] [--domain D]
//                  [--prefix P] [--estimates F.csv] [--stats F.json] [--foxglove PORT [--no-dds]] ...
// Publishes a recording (`swarmtrack record`, `launch --record`, `simulate --record`) back on DDS:
// every selected wire channel (/swarmtrack/...) decoded from its Protobuf mirror into the wire
// struct, checked as a receiver would check it, and written by a transport writer per recorded
// sender (one DDS writer speaks for one sender, as in the recorded swarm, so the receivers' writer
// pins bind exactly as they did live).
//
// Pace: without --lockstep, in file order at the recorded pace (the samples' source timestamps,
// divided by --rate) or, with --fast, without pause (keep-all writers: a reliable writer holds each
// sample until every matched reader acknowledged it). With --lockstep KINDS (e.g. `estimator`) the
// replay is the world of a lockstep run: the recorded standby tick, then per recorded step k the
// step's ground truth, its clock tick and every selected sample of step k, and it waits (event-driven,
// bounded by --lease) until every process of KINDS acknowledged step k (StepDone, and an
// estimator's estimate of step k) before step k+1; at the end the recorded stop tick. So fresh
// estimator processes fed the recorded sensing compute exactly what the recorded ones computed, and
// --estimates writes what they computed; the comparison with the recorded estimates is printed.
//
// With --foxglove PORT every channel of the file (the wire topics and the derived /scene, /tf,
// /metrics, /log, /run_info) is also served live over the Foxglove WebSocket protocol, the same
// server and options as `record` / `launch` / `simulate --foxglove`, at the replay's pace: each
// file message goes out when the DDS sample at or before it in the file was published. With
// --no-dds the replay publishes nothing on DDS and only paces the file to the live view.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "commands.h"
#include "live_view.h"
#include "swarmtrack/protocol/admission.h"
#include "swarmtrack/protocol/topic_names.h"
#include "swarmtrack/recording/mcap.h"
#include "swarmtrack/report/report.h"
#include "swarmtrack/service/service.h"
#include "swarmtrack/transport/transport.h"
#include "wire_messages.h"

namespace swarmtrack::cli {
namespace {

using transport::ClockTickPacket;
using transport::GroundTruthPacket;
using transport::HeartbeatPacket;
using transport::ProcessKind;
using transport::SetpointPacket;
using transport::StepDonePacket;

// The services' own topic names and writer QoS.
using service::StepDoneTopic;
std::string EstimateTopic(VehicleId v) {
  return service::VehicleTopic(transport::MessageTraits<protocol::TargetEstimatePacket>::kTopic, v);
}
/// The QoS the swarm's writers of `topic` use (nullopt: the type's default class).
std::optional<transport::Qos> WriterQos(const std::string& topic) {
  if (topic == transport::MessageTraits<protocol::VehicleStatePacket>::kTopic) {
    return service::LockstepDataQos();
  }
  if (topic == transport::MessageTraits<protocol::TargetEstimatePacket>::kTopic) {
    return service::SharedEstimateQos();
  }
  return std::nullopt;
}

const std::string kEstimatePrefix = EstimateTopic(0).substr(0, EstimateTopic(0).size() - 1);  // ".../v"

/// What the `replay` identity of `swarmtrack security init` may publish (its signed permissions,
/// protocol::topic::PublishGrants("replay")): the world's clock and truth and the sensing topics.
/// Each grant is "*" + a topic, or "*" + a prefix + "/*".
bool SecuredReplayMayPublish(const std::string& topic) {
  static const std::vector<std::string> grants = protocol::topic::PublishGrants("replay");
  return std::any_of(grants.begin(), grants.end(), [&](const std::string& g) {
    const std::string t = g.substr(1);  // without the leading '*' (the run's topic prefix)
    return t.size() >= 2 && t.compare(t.size() - 2, 2, "/*") == 0 ? topic.rfind(t.substr(0, t.size() - 1), 0) == 0
                                                                  : topic == t;
  });
}

template <typename T>
constexpr bool kHasStep = requires(const T& t) {
  t.step;
};

/// What a receiver checks of a sample by itself (the services' validators), so a recording that
/// carries something a swarm would reject is an error here, not a silent drop there.
template <typename T>
bool CheckSample(const T& p, std::string* why) {
  if constexpr (std::is_same_v<T, ClockTickPacket>) {
    if (p.header.sender != protocol::kWorldSender) return (*why = "tick not from the world", false);
    if (p.step_period_ns <= 0) return (*why = "step period not positive", false);
    return true;
  } else if constexpr (std::is_same_v<T, GroundTruthPacket>) {
    if (p.header.sender != protocol::kWorldSender) return (*why = "ground truth not from the world", false);
    return true;
  } else if constexpr (std::is_same_v<T, StepDonePacket>) {
    if (p.header.sender != p.vehicle) return (*why = "header.sender differs from vehicle", false);
    return true;
  } else if constexpr (std::is_same_v<T, SetpointPacket> || std::is_same_v<T, HeartbeatPacket>) {
    (void)p;
    (void)why;
    return true;
  } else {
    return protocol::IsValid(p, why);
  }
}

/// One recorded channel: its samples decoded, and one writer per recorded sender.
class Player {
 public:
  virtual ~Player() = default;
  /// Decodes and checks one message and keeps it; its step (if the type has one) in *step.
  virtual bool Add(const std::string& bytes, std::optional<std::uint64_t>* step, std::string* why) = 0;
  virtual bool CreateWriters(transport::Transport& t, bool keep_all, std::string* why) = 0;
  /// Writes sample `i` through the writer of its sender (retried while a keep-all writer is full).
  virtual bool Write(std::size_t i, core::TimePoint give_up, std::string* why) = 0;
  /// Writers with no matched reader.
  virtual std::size_t Unmatched() = 0;
  /// Waits until every writer sees at least `readers` matched readers, or `until`; true if they do.
  virtual bool WaitReaders(std::size_t readers, core::TimePoint until) = 0;
  virtual std::size_t Writers() const = 0;
  virtual const ClockTickPacket* Tick(std::size_t /*i*/) const { return nullptr; }
  virtual std::size_t Size() const = 0;
  std::string topic;  ///< DDS topic without the run's prefix
  std::uint64_t written = 0;
};

template <typename T>
class TypedPlayer final : public Player {
 public:
  bool Add(const std::string& bytes, std::optional<std::uint64_t>* step, std::string* why) override {
    typename ProtoOf<T>::Type m;
    if (!m.ParseFromString(bytes)) return (*why = "not a valid " + m.GetDescriptor()->full_name() + " message", false);
    auto decoded = AnyFromProto<T>(m);
    if (!decoded) return (*why = decoded.error().message, false);
    const T& p = *decoded;
    if (!CheckSample(p, why)) return false;
    if constexpr (kHasStep<T>) {
      *step = p.step;
    } else {
      step->reset();
    }
    auto [it, fresh] = writer_of_sender_.try_emplace(p.header.sender, writer_of_sender_.size());
    (void)fresh;
    sender_of_.push_back(it->second);
    samples_.push_back(p);
    return true;
  }
  bool CreateWriters(transport::Transport& t, bool keep_all, std::string* why) override {
    writers_.resize(writer_of_sender_.size());
    std::optional<transport::Qos> q = WriterQos(topic);
    if (keep_all) {
      transport::Qos k = q ? *q : transport::QosFor(transport::MessageTraits<T>::kQosClass);
      k.history = transport::History::kKeepAll;
      q = k;
    }
    for (const auto& [sender, index] : writer_of_sender_) {
      auto w = t.CreateWriter<T>({.topic = topic, .qos = q});
      if (!w) return (*why = topic + ": " + w.error().ToString(), false);
      writers_[index] = std::move(w).value();
    }
    return true;
  }
  bool Write(std::size_t i, core::TimePoint give_up, std::string* why) override {
    for (;;) {
      const auto s = writers_[sender_of_[i]]->Write(samples_[i]);
      if (s.ok()) {
        ++written;
        return true;
      }
      if (service::Now() >= give_up || service::StopRequested()) {
        return (*why = topic + ": write failed: " + s.error().ToString(), false);
      }
      service::SleepFor(std::chrono::milliseconds(1));  // a full keep-all history: back-pressure
    }
  }
  std::size_t Unmatched() override {
    std::size_t u = 0;
    for (auto& w : writers_) {
      auto m = w->MatchedReaders();
      if (!m.ok() || m.value() == 0) ++u;
    }
    return u;
  }
  bool WaitReaders(std::size_t readers, core::TimePoint until) override {
    for (auto& w : writers_) {
      auto r = w->WaitForReaders(readers, service::Remaining(until));
      if (!r.ok() || !r.value()) return false;
    }
    return true;
  }
  std::size_t Writers() const override { return writers_.size(); }
  std::size_t Size() const override { return samples_.size(); }
  /// Writes `p` (not from the recording) through the writer of its sender, which must exist.
  bool WriteOwn(const T& p, std::string* why) {
    auto it = writer_of_sender_.find(p.header.sender);
    if (it == writer_of_sender_.end()) return (*why = topic + ": no writer for this sender", false);
    const auto s = writers_[it->second]->Write(p);
    if (!s.ok()) return (*why = topic + ": write failed: " + s.error().ToString(), false);
    return true;
  }
  const ClockTickPacket* Tick(std::size_t i) const override {
    if constexpr (std::is_same_v<T, ClockTickPacket>) {
      return &samples_[i];
    } else {
      (void)i;
      return nullptr;
    }
  }
  const std::vector<T>& samples() const { return samples_; }

 private:
  std::vector<T> samples_;
  std::vector<std::size_t> sender_of_;
  std::map<VehicleId, std::size_t> writer_of_sender_;
  std::vector<std::unique_ptr<transport::Writer<T>>> writers_;
};

std::unique_ptr<Player> MakePlayer(const std::string& schema) {
  if (schema == "swarmtrack.wire.VehicleState") return std::make_unique<TypedPlayer<protocol::VehicleStatePacket>>();
  if (schema == "swarmtrack.wire.Observation") return std::make_unique<TypedPlayer<protocol::ObservationPacket>>();
  if (schema == "swarmtrack.wire.Consensus") return std::make_unique<TypedPlayer<protocol::ConsensusPacket>>();
  if (schema == "swarmtrack.wire.TargetEstimate")
    return std::make_unique<TypedPlayer<protocol::TargetEstimatePacket>>();
  if (schema == "swarmtrack.wire.GroundTruth") return std::make_unique<TypedPlayer<GroundTruthPacket>>();
  if (schema == "swarmtrack.wire.Setpoint") return std::make_unique<TypedPlayer<SetpointPacket>>();
  if (schema == "swarmtrack.wire.ClockTick") return std::make_unique<TypedPlayer<ClockTickPacket>>();
  if (schema == "swarmtrack.wire.StepDone") return std::make_unique<TypedPlayer<StepDonePacket>>();
  if (schema == "swarmtrack.wire.Heartbeat") return std::make_unique<TypedPlayer<HeartbeatPacket>>();
  return nullptr;
}

/// One sample to publish: player, index in it, and where the recording puts it.
struct Item {
  std::size_t player = 0;
  std::size_t index = 0;
  std::optional<std::uint64_t> step;
  std::uint64_t time_ns = 0;  ///< publish time (source timestamp), else log time
  std::size_t message = 0;    ///< index in the file's messages (file order)
};

bool ParseKind(const std::string& s, ProcessKind* k) {
  if (s == "sensing")
    *k = ProcessKind::kSensing;
  else if (s == "estimator")
    *k = ProcessKind::kEstimator;
  else if (s == "control")
    *k = ProcessKind::kControl;
  else
    return false;
  return true;
}
const char* KindName(ProcessKind k) {
  return k == ProcessKind::kSensing ? "sensing" : k == ProcessKind::kEstimator ? "estimator" : "control";
}

/// Largest absolute difference of two estimates' numbers (NaN equal to NaN: an invalid estimate
/// carries NaN); +inf if exactly one side is NaN.
double EstimateDiff(const protocol::TargetEstimatePacket& a, const protocol::TargetEstimatePacket& b) {
  double d = 0.0;
  auto one = [&d](double x, double y) {
    if (std::isnan(x) && std::isnan(y)) return;
    if (std::isnan(x) || std::isnan(y)) {
      d = std::numeric_limits<double>::infinity();
      return;
    }
    d = std::max(d, std::abs(x - y));
  };
  for (int i = 0; i < 2; ++i) {
    one(a.position(i), b.position(i));
    one(a.velocity(i), b.velocity(i));
  }
  for (int i = 0; i < 16; ++i) one(a.covariance(i / 4, i % 4), b.covariance(i / 4, i % 4));
  if (a.valid != b.valid || a.stage != b.stage) d = std::numeric_limits<double>::infinity();
  return d;
}

}  // namespace

int RunReplay(int argc, char** argv) {
  CLI::App app{
      "Publish a recording (MCAP) back on DDS: at recorded pace, as fast as possible, or as the lockstep world "
      "of fresh processes.",
      "swarmtrack replay"};
  std::string path;
  double rate = 1.0;
  bool fast = false;
  std::vector<std::string> topic_args;
  std::vector<std::string> lockstep_args;
  std::string dds = "fastdds";
  int domain = 0;
  std::string prefix;
  double lease_s = 10.0;
  double discovery_timeout_s = -1.0;
  std::string estimates_path;
  std::string stats_path;
  bool allow_incomplete = false;
  bool quiet = false;
  bool list = false;
  std::string discovery = "unicast";
  std::string discovery_server;
  std::vector<std::string> peers;
  std::string security_dir;
  LiveViewOptions live_view;
  bool no_dds = false;
  app.add_option("file", path, "MCAP recording (swarmtrack record, launch --record, simulate --record)")->required();
  auto* rate_opt = app.add_option("--rate", rate, "recorded pace times X (default 1: the recorded pace)");
  auto* fast_opt = app.add_flag("--fast", fast, "no pacing: as fast as the receivers take the samples");
  rate_opt->excludes(fast_opt);
  app.add_option("--topics", topic_args,
                 "replay only these recorded topics, comma-separated, as in the file with or without the leading '/'; "
                 "a trailing * matches a prefix (" +
                     std::string(protocol::topic::kObservation) + "/*). Default: every wire topic")
      ->delimiter(',');
  app.add_option("--lockstep", lockstep_args,
                 "be the lockstep world for these processes (sensing, estimator, control; comma-separated): per "
                 "recorded step, its tick and samples, then wait for every such process's acknowledgement")
      ->delimiter(',');
  app.add_option("--dds", dds, "fastdds | cyclonedds (default fastdds)");
  app.add_option("--domain", domain, "DDS domain id to publish on (default 0)")->check(CLI::Range(0, 232));
  app.add_option("--prefix", prefix, "topic prefix of the receiving run (their --prefix)");
  app.add_option("--lease", lease_s,
                 "--lockstep: seconds a process may take for a step before it is dropped (default 10)")
      ->check(CLI::Range(0.1, 600.0));
  app.add_option("--discovery-timeout", discovery_timeout_s,
                 "seconds to wait at start for the lockstep processes to be ready (default 60) or, without --lockstep, "
                 "for every writer to match a reader (default 5; then it starts anyway)")
      ->check(CLI::Range(0.0, 3600.0));
  app.add_option(
      "--estimates", estimates_path,
      "--lockstep estimator: write the estimates the processes published, per vehicle and step, to FILE (CSV)");
  app.add_option("--stats", stats_path, "write what was replayed (per topic) and the estimate comparison as JSON");
  app.add_flag("--allow-incomplete", allow_incomplete,
               "replay a file cut by a crash up to its last complete chunk (default: refuse it)");
  app.add_flag("--list", list, "print the replayable topics of the file (schema, samples) and exit");
  app.add_flag("--quiet", quiet, "no progress lines");
  app.add_option("--discovery", discovery, "unicast | multicast | server");
  app.add_option("--discovery-server", discovery_server, "--discovery server: A.B.C.D:PORT");
  app.add_option("--dds-peers", peers, "unicast discovery peers on other hosts")->delimiter(',');
  app.add_option("--security", security_dir,
                 "DDS Security: a directory made by 'swarmtrack security init'; the identity `replay` may publish the "
                 "clock, the ground truth and the sensing topics (the default selection then)");
  AddLiveViewOptions(app, &live_view, /*with_wait=*/true);
  app.add_flag("--no-dds", no_dds,
               "with --foxglove: publish nothing on DDS, only serve the file live at the replay's pace (a viewer "
               "of a recording; no participant is created)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  const std::string me = "swarmtrack replay: ";
  if (!(std::isfinite(rate) && rate > 0.0 && rate <= 1e6)) {
    std::cerr << me << "--rate: expected a factor in (0, 1e6], got " << rate << "\n";
    return 2;
  }
  if (!std::isfinite(lease_s) || !std::isfinite(discovery_timeout_s)) {
    std::cerr << me << "--lease / --discovery-timeout: expected seconds\n";
    return 2;
  }
  transport::TransportOptions topts;
  const std::optional<transport::Vendor> parsed_vendor = transport::ParseVendor(dds);
  if (!parsed_vendor || *parsed_vendor == transport::Vendor::kInProcess) {
    std::cerr << me << "--dds: expected fastdds or cyclonedds, got '" << dds << "'\n";
    return 2;
  }
  const transport::Vendor vendor = *parsed_vendor;
  if (!transport::ParseDiscovery(discovery, &topts.discovery)) {
    std::cerr << me << "--discovery: expected unicast, multicast or server, got '" << discovery << "'\n";
    return 2;
  }
  std::set<ProcessKind> kinds;
  for (const auto& k : lockstep_args) {
    ProcessKind kind{};
    if (!ParseKind(k, &kind)) {
      std::cerr << me << "--lockstep: expected sensing, estimator or control, got '" << k << "'\n";
      return 2;
    }
    kinds.insert(kind);
  }
  const bool lockstep = !kinds.empty();
  if (no_dds) {
    // Without DDS there is nobody to wait for or to secure, and nothing but the viewer to feed.
    std::string why_not;
    if (!live_view.enabled())
      why_not = "--no-dds without --foxglove PORT would replay to nobody";
    else if (lockstep)
      why_not = "--no-dds with --lockstep: the lockstep processes are on DDS";
    else if (!security_dir.empty())
      why_not = "--no-dds with --security: DDS Security secures DDS";
    if (!why_not.empty()) {
      std::cerr << me << why_not << "\n";
      return 2;
    }
  }
  if (!estimates_path.empty() && !kinds.count(ProcessKind::kEstimator)) {
    std::cerr << me << "--estimates needs --lockstep estimator (the estimates come from the estimator processes)\n";
    return 2;
  }

  // The file: read whole and checked end to end (CRCs, indexes) by the reader.
  recording::McapReader reader;
  std::string why;
  if (const core::Status opened = reader.Open(path); !opened.ok()) {
    std::cerr << me << opened.error().message << "\n";
    return 1;
  }
  if (!reader.info().complete) {
    if (!allow_incomplete) {
      std::cerr << me << path << " is incomplete (" << reader.info().incomplete_reason
                << "); --allow-incomplete replays it up to its last complete chunk\n";
      return 1;
    }
    std::cerr << me << "warning: " << path << " is incomplete (" << reader.info().incomplete_reason
              << "): replaying its " << reader.messages().size() << " readable messages\n";
  }

  // Wire channels: those whose schema is one of the wire messages' mirrors.
  std::map<std::uint16_t, std::string> wire_channels;  // channel id -> topic without '/'
  std::map<std::uint16_t, std::string> schema_of;
  std::map<std::string, std::uint64_t> count_of;
  for (const auto& [id, ch] : reader.channels()) {
    auto s = reader.schemas().find(ch.schema_id);
    if (s == reader.schemas().end() || ch.message_encoding != "protobuf" || !MakePlayer(s->second.name)) continue;
    wire_channels[id] = ch.topic.size() > 1 && ch.topic[0] == '/' ? ch.topic.substr(1) : ch.topic;
    schema_of[id] = s->second.name;
  }
  for (const auto& m : reader.messages()) {
    if (auto it = wire_channels.find(m.channel_id); it != wire_channels.end()) ++count_of[it->second];
  }
  if (wire_channels.empty()) {
    // A videography flight's messages (swarmtrack.wire.ShotAssignment, ...) have no player yet.
    const bool videography =
        reader.ChannelId(protocol::topic::Channel(protocol::topic::kVideographyTrajectory)).has_value();
    std::cerr << me << path << " has no wire channels (swarmtrack.wire.* messages) to replay"
              << (videography ? ": a videography recording, whose topics replay does not publish yet" : "") << "\n";
    return 1;
  }
  if (list) {
    for (const auto& [id, topic] : wire_channels)
      std::cout << topic << "  " << schema_of[id] << "  " << count_of[topic] << "\n";
    return 0;
  }
  // Selection: every --topics entry must name at least one wire channel.
  std::set<std::uint16_t> selected;
  for (std::string t : topic_args) {
    if (!t.empty() && t[0] == '/') t.erase(0, 1);
    const bool glob = !t.empty() && t.back() == '*';
    if (glob) t.pop_back();
    bool any = false;
    for (const auto& [id, topic] : wire_channels) {
      if (glob ? topic.rfind(t, 0) == 0 : topic == t) {
        selected.insert(id);
        any = true;
      }
    }
    if (!any) {
      std::cerr << me << "--topics: '" << t << (glob ? "*" : "") << "' is not a wire topic of " << path << "; it has:";
      for (const auto& [id, topic] : wire_channels) std::cerr << " " << topic;
      std::cerr << "\n";
      return 2;
    }
  }
  if (topic_args.empty()) {
    for (const auto& [id, topic] : wire_channels) {
      if (security_dir.empty() || SecuredReplayMayPublish(topic)) selected.insert(id);
    }
  }
  if (!security_dir.empty()) {
    std::string refused;
    for (std::uint16_t id : selected) {
      if (!SecuredReplayMayPublish(wire_channels[id])) refused += " " + wire_channels[id];
    }
    if (!refused.empty()) {
      std::cerr << me << "--security: the replay identity may not publish" << refused
                << " (its permissions: the clock, the ground truth and the sensing topics)\n";
      return 2;
    }
    if (selected.empty()) {
      std::cerr << me << "--security: " << path << " has none of the topics the replay identity may publish\n";
      return 2;
    }
    if (topts.discovery == transport::Discovery::kServer) {
      std::cerr << me << "--security with --discovery server is not supported (use unicast or multicast)\n";
      return 2;
    }
    // MakeTransport checks every file first and names the one that is wrong. Partition "replay":
    // receivers let it speak as any sender (it re-publishes what they said).
    topts.security = transport::SecurityOptions{.files = transport::SecurityFilesIn(security_dir, "replay", vendor),
                                                .writer_partition = "replay"};
  }

  std::vector<std::unique_ptr<Player>> players;
  std::map<std::uint16_t, std::size_t> player_of;
  std::optional<std::size_t> clock_player;
  for (std::uint16_t id : selected) {
    player_of[id] = players.size();
    players.push_back(MakePlayer(schema_of[id]));
    players.back()->topic = wire_channels[id];
    if (wire_channels[id] == transport::MessageTraits<ClockTickPacket>::kTopic) clock_player = players.size() - 1;
  }
  if (lockstep && !clock_player) {
    std::cerr << me << "--lockstep: the replay is the world, so it needs the clock (" << protocol::topic::kClock
              << ") among the replayed topics"
              << (!reader.ChannelId(protocol::topic::Channel(protocol::topic::kClock)) ? ", and " + path + " has none"
                                                                                       : std::string())
              << "\n";
    return 2;
  }

  // Decode and check everything before publishing anything. The recorded estimates and step
  // acknowledgements are read whether or not they are replayed: the comparison, and whom to wait for.
  std::vector<Item> items;
  std::map<std::pair<VehicleId, std::uint64_t>, protocol::TargetEstimatePacket> recorded_estimates;
  std::map<ProcessKind, std::set<VehicleId>> recorded_processes;
  const bool publish_times = std::all_of(reader.messages().begin(), reader.messages().end(), [&](const auto& m) {
    return !selected.count(m.channel_id) || m.publish_time_ns > 0;
  });
  std::map<std::uint16_t, std::uint64_t> index_in_channel;
  for (const auto& m : reader.messages()) {
    auto wc = wire_channels.find(m.channel_id);
    if (wc == wire_channels.end()) continue;
    const std::uint64_t nth = ++index_in_channel[m.channel_id];
    auto fail = [&](const std::string& what) {
      std::cerr << me << path << ": /" << wc->second << " message " << nth << " (log time " << m.log_time_ns
                << " ns): " << what << "\n";
      return 1;
    };
    const std::string& schema = schema_of[m.channel_id];
    if (schema == "swarmtrack.wire.TargetEstimate" && wc->second.rfind(kEstimatePrefix, 0) == 0) {
      wire::TargetEstimate e;
      if (!e.ParseFromString(m.data)) return fail("undecodable estimate: not a swarmtrack.wire.TargetEstimate");
      const auto p = recording::FromProto(e);
      if (!p) return fail("undecodable estimate: " + p.error().message);
      recorded_estimates[{p->header.sender, p->step}] = *p;
    }
    if (schema == "swarmtrack.wire.StepDone") {
      wire::StepDone d;
      if (d.ParseFromString(m.data) && d.step() < service::kStopAckStep) {
        recorded_processes[static_cast<ProcessKind>(std::min<std::uint32_t>(d.process(), 255))].insert(d.vehicle());
      }
    }
    auto pl = player_of.find(m.channel_id);
    if (pl == player_of.end()) continue;
    Item it;
    it.player = pl->second;
    it.index = players[pl->second]->Size();
    if (!players[pl->second]->Add(m.data, &it.step, &why)) return fail(why);
    it.time_ns = publish_times ? m.publish_time_ns : m.log_time_ns;
    it.message = static_cast<std::size_t>(&m - reader.messages().data());
    items.push_back(it);
  }
  if (items.empty()) {
    std::cerr << me << "the selected topics of " << path << " hold no samples\n";
    return 1;
  }

  // Lockstep: the recorded ticks split the samples into steps.
  std::optional<std::size_t> standby_item, stop_item;
  std::vector<std::size_t> step_items;                             // tick items in order
  std::map<std::uint64_t, std::vector<std::size_t>> step_samples;  // step -> its samples (truth first)
  std::vector<std::size_t> pre_run, post_run;
  std::set<std::pair<VehicleId, ProcessKind>> expected;
  if (lockstep) {
    std::set<std::uint64_t> tick_steps;
    for (std::size_t i = 0; i < items.size(); ++i) {
      if (items[i].player != *clock_player) continue;
      const ClockTickPacket& t = *players[*clock_player]->Tick(items[i].index);
      if (t.stop) {
        if (!stop_item) stop_item = i;
      } else if (t.step == service::kStandbyStep) {
        if (!standby_item && step_items.empty()) standby_item = i;
      } else if (tick_steps.insert(t.step).second) {
        step_items.push_back(i);
      }
    }
    if (step_items.empty()) {
      std::cerr << me << path << " has no step ticks on " << protocol::topic::kClock << ": not a lockstep recording\n";
      return 1;
    }
    bool in_run = false;
    bool after_stop = false;
    std::uint64_t current = 0;
    for (std::size_t i = 0; i < items.size(); ++i) {
      if (items[i].player == *clock_player) {
        const ClockTickPacket& t = *players[*clock_player]->Tick(items[i].index);
        if (t.stop) after_stop = true;
        if (!t.stop && t.step != service::kStandbyStep) {
          in_run = true;
          current = t.step;
        }
        continue;
      }
      auto& s = items[i].step;
      if (s && tick_steps.count(*s)) {
        auto& bucket = step_samples[*s];
        if (players[items[i].player]->topic == transport::MessageTraits<GroundTruthPacket>::kTopic) {
          bucket.insert(bucket.begin(), i);  // the world publishes a step's truth before its tick
        } else {
          bucket.push_back(i);
        }
      } else if (after_stop) {
        post_run.push_back(i);
      } else if (in_run) {
        step_samples[current].push_back(i);
      } else {
        pre_run.push_back(i);
      }
    }
    for (ProcessKind k : kinds) {
      const auto& v = recorded_processes[k];
      if (v.empty()) {
        std::cerr << me << "--lockstep " << KindName(k) << ": " << path
                  << " has no step acknowledgements of such processes (" << StepDoneTopic(k)
                  << "): whom to wait for is unknown\n";
        return 1;
      }
      for (VehicleId id : v) expected.insert({id, k});
    }
  }

  // --foxglove: every channel of the file, registered before anything is published, with the
  // file's schemas as they are (so a viewer decodes exactly what a file viewer would).
  std::unique_ptr<live::FoxgloveServer> server;
  std::map<std::uint16_t, std::uint16_t> live_channel;  // file channel id -> server channel id
  if (live_view.enabled()) {
    server = StartLiveView("replay", live_view);
    if (!server) return 1;
    std::map<std::uint16_t, std::uint16_t> live_schema;
    for (const auto& [id, sc] : reader.schemas()) {
      const auto got = server->AddSchema(sc.name, sc.encoding, sc.data);
      if (!got) {
        std::cerr << me << "--foxglove: schema " << sc.name << ": " << got.error().message << "\n";
        return 1;
      }
      live_schema[id] = *got;
    }
    for (const auto& [id, ch] : reader.channels()) {
      const std::uint16_t schema = ch.schema_id == 0 ? 0 : live_schema[ch.schema_id];
      const auto got = server->AddChannel(ch.topic, ch.message_encoding, schema, ch.metadata);
      if (!got) {
        std::cerr << me << "--foxglove: channel " << ch.topic << ": " << got.error().message << "\n";
        return 1;
      }
      live_channel[id] = *got;
    }
  }
  const auto& file_messages = reader.messages();
  std::size_t served = 0;  // file messages before this one went to the live view
  bool live_failed = false;
  // Serves the file's messages [served, end) live (nothing without --foxglove).
  auto serve_until = [&](std::size_t end) {
    if (!server || live_failed) return;
    for (; served < end && served < file_messages.size(); ++served) {
      const auto& m = file_messages[served];
      auto c = live_channel.find(m.channel_id);
      if (c == live_channel.end()) continue;
      if (const core::Status written = server->Write(c->second, m.log_time_ns, m.publish_time_ns, m.data);
          !written.ok()) {
        std::cerr << me << "--foxglove: " << written.error().message << "\n";
        live_failed = true;
        return;
      }
    }
  };

  // The participant and its endpoints.
  topts.domain_id = static_cast<std::uint32_t>(domain);
  topts.topic_prefix = prefix;
  topts.discovery_server = discovery_server;
  for (const auto& p : peers) topts.peers.push_back(p);
  topts.max_participants_per_host = std::max<std::uint32_t>(topts.max_participants_per_host, 3 * 64 + 17);
  topts.name = "swarmtrack-replay";
  service::InstallStopHandler();
  std::unique_ptr<transport::Transport> t;
  if (!no_dds) {
    auto made = transport::MakeTransport(vendor, topts);
    if (!made) {
      std::cerr << me << made.error().ToString() << "\n";
      return 1;
    }
    t = std::move(made).value();
    for (auto& p : players) {
      if (!p->CreateWriters(*t, fast && !lockstep, &why)) {
        std::cerr << me << why << "\n";
        return 1;
      }
    }
  }
  // --lockstep: the world's readers of what the processes answer (validated and pinned as the world
  // does), and per vehicle the readers of its estimate topic that a live swarm has besides the world
  // (the vehicle's sensing and control): an estimator waits for three before it starts.
  std::uint64_t current_step = 0;
  std::map<ProcessKind, std::unique_ptr<transport::Reader<StepDonePacket>>> done_readers;
  std::map<ProcessKind, protocol::WriterPin> done_pins;
  std::map<VehicleId, std::vector<std::unique_ptr<transport::Reader<protocol::TargetEstimatePacket>>>> est_readers;
  protocol::WriterPin est_pin{2};
  for (ProcessKind k : kinds) {
    auto r = t->CreateReader<StepDonePacket>({.topic = StepDoneTopic(k),
                                              .qos = service::DeepReaderQos(transport::QosClass::kClock),
                                              .ignore_own_participant = true});
    if (!r) {
      std::cerr << me << r.error().ToString() << "\n";
      return 1;
    }
    done_pins.emplace(k, protocol::WriterPin{2});
    r.value()->SetValidator([k](const StepDonePacket& p, std::string* w) {
      if (p.header.sender != p.vehicle) return (*w = "wrong sender", false);
      if (p.process != k) return (*w = "not this kind of process", false);
      return true;
    });
    r.value()->SetWriterCheck(
        [&done_pins, &current_step, k](const StepDonePacket& p, std::uint64_t writer, std::string* w) {
          if (done_pins.at(k).Check(p.vehicle, writer, current_step) == protocol::WriterPin::Verdict::kForeign)
            return (*w = "not from the writer that speaks for this process", false);
          return true;
        });
    done_readers[k] = std::move(r).value();
  }
  if (kinds.count(ProcessKind::kEstimator)) {
    for (VehicleId v : recorded_processes[ProcessKind::kEstimator]) {
      for (int copy = 0; copy < 3; ++copy) {
        auto r = t->CreateReader<protocol::TargetEstimatePacket>(
            {.topic = EstimateTopic(v), .qos = std::nullopt, .ignore_own_participant = true});
        if (!r) {
          std::cerr << me << r.error().ToString() << "\n";
          return 1;
        }
        if (copy == 0) {
          r.value()->SetValidator([v](const protocol::TargetEstimatePacket& p, std::string* w) {
            if (!protocol::IsValid(p, w)) return false;
            if (p.header.sender != v) return (*w = "wrong sender for this vehicle's topic", false);
            return true;
          });
          r.value()->SetWriterCheck(
              [&est_pin, &current_step](const protocol::TargetEstimatePacket& p, std::uint64_t writer, std::string* w) {
                if (est_pin.Check(p.header.sender, writer, current_step) == protocol::WriterPin::Verdict::kForeign)
                  return (*w = "not from the writer that speaks for this vehicle", false);
                return true;
              });
        }
        est_readers[v].push_back(std::move(r).value());
      }
    }
  }

  if (server) WaitForLiveViewer("replay", live_view, *server);
  const auto started = service::Now();
  std::cerr << me << path << ": " << items.size() << " samples on " << players.size() << " topics -> "
            << (no_dds ? std::string("no DDS (live view only)")
                       : "domain " + std::to_string(domain) + ", prefix '" + prefix + "' (" + dds + ")")
            << ", "
            << (lockstep ? "lockstep world"
                : fast   ? "fast"
                         : "recorded pace x " + std::to_string(rate))
            << "\n";
  auto seconds = [](double s) { return core::Seconds(s); };
  const double discovery_s = discovery_timeout_s >= 0.0 ? discovery_timeout_s : lockstep ? 60.0 : 5.0;
  // Publishes item i on DDS, then serves the file up to and including it live.
  auto write = [&](std::size_t i) {
    if (!no_dds && !players[items[i].player]->Write(items[i].index, service::Now() + seconds(lease_s), &why)) {
      std::cerr << me << why << "\n";
      return false;
    }
    serve_until(items[i].message + 1);
    return !live_failed;
  };
  auto next_progress = service::Now() + std::chrono::seconds(5);
  auto progress = [&](const std::string& what) {
    if (quiet || service::Now() < next_progress) return;
    next_progress = service::Now() + std::chrono::seconds(5);
    std::cerr << me << what << ", " << std::chrono::duration<double>(service::Now() - started).count() << " s\n";
  };

  nlohmann::json stats;
  std::map<std::pair<VehicleId, std::uint64_t>, protocol::TargetEstimatePacket> fresh_estimates;
  std::vector<std::pair<std::uint64_t, std::string>> dropped;
  std::uint64_t steps_done = 0;
  bool failed = false;
  double run_wall_s = 0.0;

  if (!lockstep) {
    // Every writer matched by a reader (volatile writers send nothing to a reader that is not there yet).
    const auto until = service::Now() + seconds(no_dds ? 0.0 : discovery_s);
    std::size_t unmatched = 0;
    for (; !no_dds;) {
      unmatched = 0;
      for (auto& p : players) unmatched += p->Unmatched();
      if (unmatched == 0 || service::Now() >= until || service::StopRequested()) break;
      // Discovery has no event to wait on across all writers: poll it (start-up only).
      service::SleepFor(std::chrono::milliseconds(20));
    }
    if (unmatched > 0) std::cerr << me << unmatched << " writers have no reader yet; replaying anyway\n";
    const auto t0 = service::Now();
    const std::uint64_t first = items.front().time_ns;
    serve_until(items.front().message);  // what the file has before its first sample (/run_info)
    for (std::size_t i = 0; i < items.size() && !service::StopRequested(); ++i) {
      if (!fast && items[i].time_ns > first) {
        // Pacing to the recording's clock (not synchronisation): sleep until the sample is due.
        const auto due = t0 + core::Seconds(static_cast<double>(items[i].time_ns - first) * 1e-9 / rate);
        if (due > service::Now()) service::SleepUntil(due);
      }
      if (!write(i)) {
        failed = true;
        break;
      }
      // The file's other messages up to the next sample go out with this one (the derived channels
      // of a step follow its samples in the file).
      serve_until(i + 1 < items.size() ? items[i + 1].message : file_messages.size());
      progress(std::to_string(i + 1) + " of " + std::to_string(items.size()) + " samples");
    }
    run_wall_s = std::chrono::duration<double>(service::Now() - t0).count();
  } else {
    auto& clock = *players[*clock_player];
    auto& clock_writer = static_cast<TypedPlayer<ClockTickPacket>&>(clock);
    const ClockTickPacket first_tick = *clock.Tick(items[step_items.front()].index);
    const ClockTickPacket last_tick = *clock.Tick(items[step_items.back()].index);
    // Start-up: the standby tick (transient-local: late joiners get it); every expected process
    // answers "ready" once its endpoints matched. A recording that began after it (a recorder
    // started late) gets one made as the world makes it, from the world's (replayed) clock writer.
    if (standby_item) {
      if (!write(*standby_item)) return 1;
    } else {
      ClockTickPacket standby = first_tick;
      standby.header.sequence = first_tick.header.sequence > 1 ? first_tick.header.sequence - 1 : 0;
      standby.header.stamp_ns = 0;
      standby.step = service::kStandbyStep;
      standby.sim_time_ns = 0;
      if (!clock_writer.WriteOwn(standby, &why)) {
        std::cerr << me << why << "\n";
        return 1;
      }
    }
    for (std::size_t i : pre_run) {
      if (!write(i)) return 1;
    }
    std::set<std::pair<VehicleId, ProcessKind>> ready;
    auto take_done = [&](std::set<std::pair<VehicleId, ProcessKind>>* into, std::uint64_t step) {
      for (auto& [k, r] : done_readers) {
        auto got = r->Take();
        if (!got.ok()) continue;
        for (const auto& d : got.value()) {
          if (d.step == step) into->insert({d.vehicle, d.process});
        }
      }
    };
    auto wait_missing = [&](const std::set<std::pair<VehicleId, ProcessKind>>& want,
                            const std::set<std::pair<VehicleId, ProcessKind>>& have, std::chrono::nanoseconds slice) {
      for (const auto& p : want) {
        if (!have.count(p)) {
          (void)done_readers[p.second]->Wait(slice);
          return;
        }
      }
    };
    const auto ready_until = service::Now() + seconds(discovery_s);
    auto next_ready_report = service::Now() + std::chrono::seconds(10);
    while (!service::StopRequested() && service::Now() < ready_until) {
      take_done(&ready, service::kReadyStep);
      if (std::includes(ready.begin(), ready.end(), expected.begin(), expected.end())) break;
      if (!quiet && service::Now() >= next_ready_report) {
        std::cerr << me << ready.size() << " of " << expected.size() << " processes ready\n";
        next_ready_report += std::chrono::seconds(10);
      }
      wait_missing(expected, ready, std::chrono::milliseconds(100));
    }
    std::set<std::pair<VehicleId, ProcessKind>> live;
    for (const auto& p : expected) {
      if (ready.count(p)) {
        live.insert(p);
      } else {
        std::cerr << me << KindName(p.second) << "-" << p.first << " never became ready\n";
      }
    }
    // "Ready" proves a process's readers matched our writers, not that our writers matched its
    // readers, and the replayed data is volatile: a writer that has not seen a reader yet sends it
    // nothing, and that process would wait out its lease at step 0. So each replayed writer also
    // waits for the readers the live processes have on its topic.
    auto readers_of = [&](const std::string& topic) {
      std::size_t n = 0;
      for (const auto& [v, k] : live) {
        const bool sensing = k == ProcessKind::kSensing, estimator = k == ProcessKind::kEstimator,
                   control = k == ProcessKind::kControl;
        if (topic == transport::MessageTraits<protocol::VehicleStatePacket>::kTopic) {
          n += (estimator || control) ? 1 : 0;
        } else if (topic == transport::MessageTraits<GroundTruthPacket>::kTopic) {
          n += sensing ? 1 : 0;
        } else if (topic == service::VehicleTopic(transport::MessageTraits<protocol::ObservationPacket>::kTopic, v)) {
          n += estimator ? 1 : 0;
        } else if (topic ==
                   service::VehicleTopic(transport::MessageTraits<protocol::TargetEstimatePacket>::kTopic, v)) {
          n += (sensing || control) ? 1 : 0;
        }
      }
      return n;
    };
    for (auto& p : players) {
      const std::size_t want = readers_of(p->topic);
      if (want > 0 && !p->WaitReaders(want, ready_until)) {
        std::cerr << me << p->topic << ": a writer sees fewer than the " << want
                  << " readers of the lockstep processes; replaying anyway\n";
      }
    }
    if (live.empty()) {
      std::cerr << me << "no " << (kinds.size() == 1 ? KindName(*kinds.begin()) : "lockstep")
                << " process answered the standby tick within " << discovery_s << " s (domain " << domain
                << ", prefix '" << prefix << "')\n";
      return 1;
    }
    const auto t0 = service::Now();
    const std::uint64_t first_time = items[step_items.front()].time_ns;
    for (std::size_t s = 0; s < step_items.size() && !service::StopRequested(); ++s) {
      const std::size_t tick_item = step_items[s];
      const std::uint64_t k = clock.Tick(items[tick_item].index)->step;
      current_step = k;
      if (rate_opt->count() > 0 && items[tick_item].time_ns > first_time) {
        // --rate: a step no sooner than its recorded time / rate (pacing, not synchronisation).
        const auto due = t0 + core::Seconds(static_cast<double>(items[tick_item].time_ns - first_time) * 1e-9 / rate);
        if (due > service::Now()) service::SleepUntil(due);
      }
      const auto& bucket = step_samples[k];
      std::size_t b = 0;
      // The step's ground truth, then its tick, then the rest in recorded order.
      for (; b < bucket.size() &&
             players[items[bucket[b]].player]->topic == transport::MessageTraits<GroundTruthPacket>::kTopic;
           ++b) {
        if (!write(bucket[b])) return 1;
      }
      if (!write(tick_item)) return 1;
      for (; b < bucket.size(); ++b) {
        if (!write(bucket[b])) return 1;
      }
      std::set<std::pair<VehicleId, ProcessKind>> done;
      std::set<VehicleId> estimated;
      auto answered = [&](const std::pair<VehicleId, ProcessKind>& p) {
        return done.count(p) && (p.second != ProcessKind::kEstimator || estimated.count(p.first));
      };
      const auto deadline = service::Now() + seconds(lease_s);
      for (;;) {
        take_done(&done, k);
        for (auto& [v, rs] : est_readers) {
          for (std::size_t c = 0; c < rs.size(); ++c) {
            auto got = rs[c]->Take();
            if (!got.ok() || c != 0) continue;  // the stand-ins only keep their histories empty
            for (const auto& e : got.value()) {
              fresh_estimates[{v, e.step}] = e;
              if (e.step == k) estimated.insert(v);
            }
          }
        }
        if (std::all_of(live.begin(), live.end(), answered) || service::StopRequested()) break;
        const auto left = deadline - service::Now();
        if (left <= core::Duration::zero()) break;
        const auto slice = std::min<std::chrono::nanoseconds>(left, std::chrono::milliseconds(100));
        // Block on the reader of the first missing answer (every one is needed before the step ends).
        for (const auto& p : live) {
          if (!done.count(p)) {
            (void)done_readers[p.second]->Wait(slice);
            break;
          }
          if (!answered(p)) {
            (void)est_readers[p.first][0]->Wait(slice);
            break;
          }
        }
      }
      for (auto it = live.begin(); it != live.end();) {
        if (!answered(*it) && !service::StopRequested()) {
          std::cerr << me << "step " << k << ": " << KindName(it->second) << "-" << it->first
                    << " did not answer within the lease (" << lease_s << " s): dropped\n";
          dropped.push_back({k, std::string(KindName(it->second)) + "-" + std::to_string(it->first)});
          it = live.erase(it);
        } else {
          ++it;
        }
      }
      ++steps_done;
      progress("step " + std::to_string(s + 1) + " of " + std::to_string(step_items.size()));
      if (live.empty()) {
        std::cerr << me << "every lockstep process is gone: stopping\n";
        failed = true;
        break;
      }
    }
    run_wall_s = std::chrono::duration<double>(service::Now() - t0).count();
    // The end: the recorded stop tick (or one made like the world's), and every live process's ack.
    // Also after an interruption or a cut recording: the processes must not wait for a step that
    // never comes.
    if (stop_item && steps_done == step_items.size()) {
      if (!write(*stop_item)) return 1;
    } else {
      ClockTickPacket stop = last_tick;
      stop.header.sequence = last_tick.header.sequence + 1;
      stop.header.stamp_ns = 0;
      stop.step = current_step + 1;
      stop.sim_time_ns = 0;
      stop.step_period_ns = 1;
      stop.stop = true;
      if (!clock_writer.WriteOwn(stop, &why)) std::cerr << me << why << "\n";
    }
    if (steps_done == step_items.size()) {
      for (std::size_t i : post_run) (void)write(i);
    }
    std::set<std::pair<VehicleId, ProcessKind>> acked;
    const auto until = service::Now() + seconds(lease_s);
    while (service::Now() < until) {
      take_done(&acked, service::kStopAckStep);
      if (std::includes(acked.begin(), acked.end(), live.begin(), live.end())) break;
      wait_missing(live, acked, std::chrono::milliseconds(100));
    }
    // Estimates that came after the last step's acknowledgement.
    for (auto& [v, rs] : est_readers) {
      auto got = rs[0]->Take();
      if (got.ok()) {
        for (const auto& e : got.value()) fresh_estimates[{v, e.step}] = e;
      }
    }
  }

  if (!failed && !service::StopRequested()) serve_until(file_messages.size());  // the file's tail (/run_info's end)
  if (server) {
    // The queued frames go out (up to the flush timeout), then every viewer is told the replay ended.
    if (const core::Status closed = server->Close(); !closed.ok())
      std::cerr << me << "--foxglove: " << closed.error().message << "\n";
    const live::ServerStats ls = server->stats();
    stats["live_view"] = {{"messages_in", ls.messages_in},
                          {"messages_sent", ls.messages_sent},
                          {"bytes_sent", ls.bytes_sent},
                          {"messages_dropped", ls.messages_dropped},
                          {"clients", ls.clients_connected}};
    std::cerr << me << "live view: " << ls.messages_sent << " messages to " << ls.clients_connected << " clients ("
              << ls.messages_dropped << " dropped to slow clients) of " << ls.messages_in << " served of "
              << file_messages.size() << " in the file\n";
    if (live_failed) failed = true;
  }
  const double wall_s = std::chrono::duration<double>(service::Now() - started).count();
  std::uint64_t samples = 0;
  stats["topics"] = nlohmann::json::array();
  for (const auto& p : players) {
    samples += p->written;
    stats["topics"].push_back({{"topic", p->topic}, {"written", p->written}, {"writers", p->Writers()}});
  }
  stats["samples"] = samples;
  stats["steps"] = steps_done;
  stats["wall_s"] = wall_s;
  stats["run_wall_s"] = run_wall_s;
  stats["mode"] = lockstep ? "lockstep" : fast ? "fast" : "rate";
  stats["dds"] = !no_dds;
  stats["dropped"] = nlohmann::json::array();
  for (const auto& [k, who] : dropped) stats["dropped"].push_back({{"step", k}, {"process", who}});
  std::cerr << me << samples << (no_dds ? " samples on DDS (--no-dds)" : " samples")
            << (lockstep ? ", " + std::to_string(steps_done) + " steps" : "") << " in " << run_wall_s << " s"
            << (service::StopRequested() ? " (interrupted)" : "") << "\n";
  if (kinds.count(ProcessKind::kEstimator)) {
    // The fresh estimates against the recorded ones, per vehicle and step.
    std::uint64_t compared = 0, identical = 0, missing = 0;
    double max_diff = 0.0;
    for (const auto& [key, rec] : recorded_estimates) {
      if (!recorded_processes[ProcessKind::kEstimator].count(key.first)) continue;
      if (std::none_of(step_items.begin(), step_items.begin() + static_cast<std::ptrdiff_t>(steps_done),
                       [&](std::size_t i) { return players[*clock_player]->Tick(items[i].index)->step == key.second; }))
        continue;
      auto f = fresh_estimates.find(key);
      if (f == fresh_estimates.end()) {
        ++missing;
        continue;
      }
      ++compared;
      const double d = EstimateDiff(f->second, rec);
      if (d == 0.0) ++identical;
      max_diff = std::max(max_diff, d);
    }
    stats["estimates"] = {{"received", fresh_estimates.size()},
                          {"recorded", recorded_estimates.size()},
                          {"compared", compared},
                          {"identical", identical},
                          {"missing", missing},
                          {"max_abs_diff", max_diff}};
    std::cerr << me << "estimates: " << fresh_estimates.size() << " received, " << compared
              << " compared with the recording: " << identical << " identical, max |difference| " << max_diff
              << (missing > 0 ? ", " + std::to_string(missing) + " recorded ones not received" : "") << "\n";
    if (!estimates_path.empty()) {
      std::ofstream out(estimates_path);
      out << "vehicle,step,valid,stage,x,y,vx,vy";
      for (int i = 0; i < 16; ++i) out << ",c" << i / 4 << i % 4;
      out << "\n";
      char buf[32];
      auto num = [&](double x) {
        std::snprintf(buf, sizeof buf, "%.17g", x);
        return std::string(buf);
      };
      for (const auto& [key, e] : fresh_estimates) {
        out << key.first << "," << key.second << "," << (e.valid ? 1 : 0) << "," << static_cast<int>(e.stage) << ","
            << num(e.position.x()) << "," << num(e.position.y()) << "," << num(e.velocity.x()) << ","
            << num(e.velocity.y());
        for (int i = 0; i < 16; ++i) out << "," << num(e.covariance(i / 4, i % 4));
        out << "\n";
      }
      if (!out) {
        std::cerr << me << "cannot write " << estimates_path << "\n";
        return 1;
      }
    }
  }
  if (!stats_path.empty()) {
    if (const core::Status written = report::WriteJsonFile(stats_path, stats); !written.ok()) {
      std::cerr << me << written.error().message << "\n";
      return 1;
    }
  }
  return failed ? 1 : 0;
}

}  // namespace swarmtrack::cli
