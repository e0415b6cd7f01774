// `swarmtrack record --scenario VIDEOGRAPHY.toml ...`: the DDS recorder of a videography flight
// (services/videography): the planner's assignment, the world's filmed targets, every drone's
// sensing (its target prediction) and predicted trajectories, each sample as its Protobuf mirror on "/<topic>" with the
// writer's source timestamp as publish time and t_k as log time, plus the derived channels (/scene, /tf, /metrics,
// /log, /run_info) of `simulate --record` (recording::VideographyRecorder, the same code). Per DDS
// writer the header sequence numbers are counted as in the bearing-only recorder. With a world
// started with --recorder (launch --record) it is a lockstep participant: it announces ready once
// every expected writer matched and the assignment is in, and acknowledges step k once the target,
// every drone's target prediction and trajectory of k are recorded.

#include "record_videography.h"

#include <sys/resource.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <type_traits>

#include "swarmtrack/recording/videography_recorder.h"
#include "swarmtrack/report/report.h"
#include "swarmtrack/service/service.h"
#include "swarmtrack/videography/scenario.h"

namespace swarmtrack::cli {
namespace {

struct Count {
  VehicleId sender = kInvalidVehicle;
  std::uint64_t received = 0, first_sequence = 0, last_sequence = 0, missed = 0, out_of_order = 0;
  void Add(VehicleId s, std::uint64_t q) {
    sender = s;
    if (received++ == 0) {
      first_sequence = last_sequence = q;
      return;
    }
    if (q <= last_sequence) {
      ++out_of_order;
      return;
    }
    missed += q - last_sequence - 1;
    last_sequence = q;
  }
};

/// One topic: its reader, the channel metadata and per-writer counts.
template <typename T>
struct Topic {
  std::string topic;  ///< without the run's prefix
  std::unique_ptr<transport::Reader<T>> reader;
  std::map<std::string, std::string> meta;
  std::size_t expected_writers = 0;
  bool reliable = true;
  std::map<std::uint64_t, Count> writers;
};

template <typename T>
bool Open(transport::Transport& t, const std::string& prefix, transport::Qos writer_qos, std::size_t expected,
          Topic<T>* out) {
  out->topic = std::string(transport::MessageTraits<T>::kTopic);
  transport::Qos q = writer_qos;
  q.history = transport::History::kKeepAll;  // nothing that arrived is pushed out before it is taken
  auto r = t.CreateReader<T>({.topic = std::nullopt, .qos = q, .ignore_own_participant = true});
  if (!r) {
    std::cerr << "swarmtrack record: " << out->topic << ": " << r.error().ToString() << "\n";
    return false;
  }
  out->reader = std::move(r).value();
  out->meta = {{"dds_topic", prefix + out->topic},
               {"reliability", q.reliability == transport::Reliability::kReliable ? "reliable" : "best_effort"},
               {"durability", q.durability == transport::Durability::kTransientLocal ? "transient_local" : "volatile"}};
  out->reliable = q.reliability == transport::Reliability::kReliable;
  out->expected_writers = expected;
  return true;
}

/// Takes what there is; `put` writes each sample. Returns the number taken.
template <typename T, typename Put>
std::size_t Drain(Topic<T>& tp, Put put) {
  std::vector<transport::detail::SampleMeta> meta;
  auto got = tp.reader->TakeWithMeta(&meta);
  if (!got.ok()) return 0;
  for (std::size_t i = 0; i < got.value().size(); ++i) {
    const T& s = got.value()[i];
    const auto m = i < meta.size() ? meta[i] : transport::detail::SampleMeta{};
    tp.writers[m.writer].Add(s.header.sender, s.header.sequence);
    put(s, m.source_timestamp_ns > 0 ? static_cast<std::uint64_t>(m.source_timestamp_ns) : 0, tp.meta);
  }
  return got.value().size();
}

template <typename T>
nlohmann::json Stats(const Topic<T>& tp, std::uint64_t* missed, std::uint64_t* before_first) {
  nlohmann::json tj{{"topic", tp.topic},
                    {"reliable", tp.reliable},
                    {"rejected", tp.reader->Total().rejected},
                    {"writers", nlohmann::json::array()}};
  for (const auto& [id, c] : tp.writers) {
    const std::uint64_t bf = c.first_sequence > 0 ? c.first_sequence - 1 : 0;
    *missed += c.missed;
    *before_first += bf;
    tj["writers"].push_back({{"sender", c.sender},
                             {"received", c.received},
                             {"first_sequence", c.first_sequence},
                             {"last_sequence", c.last_sequence},
                             {"missed", c.missed},
                             {"missed_before_first", bf},
                             {"out_of_order", c.out_of_order}});
  }
  return tj;
}

}  // namespace

int RunRecordVideography(const VideographyRecordArgs& a) {
  namespace vg = videography;
  vg::VideographyScenario sc;
  auto loaded = vg::LoadVideographyScenario(a.scenario_path, a.sets);
  if (!loaded) {
    for (const auto& e : loaded.error().Lines()) std::cerr << "error: " << e << "\n";
    return 2;
  }
  sc = std::move(loaded).value();
  recording::VideographyRunInfo info;
  info.command = a.command;
  info.scenario_path = a.scenario_path;
  {
    std::ifstream in(a.scenario_path);
    std::stringstream text;
    text << in.rdbuf();
    info.scenario_toml = text.str();
  }
  info.sets = a.sets;
  info.trial = a.trial;
  info.duration_s = a.duration_s;
  const auto drones = static_cast<std::size_t>(sc.drones);
  transport::TransportOptions topts = a.transport;
  topts.max_participants_per_host = std::max(topts.max_participants_per_host, static_cast<std::uint32_t>(drones + 18));
  topts.name = "swarmtrack-record";
  service::InstallStopHandler();
  auto made = transport::MakeTransport(a.vendor, topts);
  if (!made) {
    std::cerr << "swarmtrack record: " << made.error().ToString() << "\n";
    return 1;
  }
  std::unique_ptr<transport::Transport> t = std::move(made).value();

  std::vector<recording::MessageSink*> sinks;
  recording::McapWriter file;
  std::string why;
  if (!a.out_path.empty()) {
    if (const core::Status opened = file.Open(a.out_path, a.writer); !opened.ok()) {
      std::cerr << "swarmtrack record: " << opened.error().message << "\n";
      return 1;
    }
    sinks.push_back(&file);
  }
  if (a.server != nullptr) sinks.push_back(a.server);
  recording::TeeSink tee(sinks);

  // The services' QoS (services/videography/common.cc): the assignment a command, trajectories as
  // the shared estimate topic, targets as lockstep data.
  Topic<protocol::ShotAssignmentPacket> assignment;
  Topic<protocol::FilmedTargetPacket> target;
  Topic<protocol::PredictedTrajectoryPacket> trajectory;
  Topic<protocol::TargetPredictionPacket> prediction;  // every drone's sensing (as its drone's reader)
  if (!Open(*t, a.transport.topic_prefix, transport::QosFor(transport::QosClass::kCommand), 1, &assignment) ||
      !Open(*t, a.transport.topic_prefix, service::LockstepDataQos(), 1, &target) ||
      !Open(*t, a.transport.topic_prefix, service::SharedEstimateQos(), drones, &trajectory) ||
      !Open(*t, a.transport.topic_prefix, service::SharedEstimateQos(), drones, &prediction)) {
    return 1;
  }
  recording::VideographyRecorder rec;
  rec.SetWireMetadata({{"/" + assignment.topic, assignment.meta},
                       {"/" + target.topic, target.meta},
                       {"/" + trajectory.topic, trajectory.meta},
                       {"/" + prediction.topic, prediction.meta}});
  if (const core::Status opened =
          rec.Open(sinks.size() > 1 ? static_cast<recording::MessageSink*>(&tee) : sinks.front(), sc, info);
      !opened.ok()) {
    std::cerr << "swarmtrack record: " << opened.error().message << "\n";
    return 1;
  }
  std::unique_ptr<transport::Writer<transport::StepDonePacket>> done_w;
  {
    auto w = t->CreateWriter<transport::StepDonePacket>(
        {.topic = service::StepDoneTopic(transport::ProcessKind::kTool), .qos = std::nullopt});
    if (!w) {
      std::cerr << "swarmtrack record: " << w.error().ToString() << "\n";
      return 1;
    }
    done_w = std::move(w).value();
  }
  std::uint64_t done_sequence = 0;
  const auto announce = [&](std::uint64_t s) {
    transport::StepDonePacket d;
    d.header.sender = protocol::kWorldSender;
    d.header.sequence = ++done_sequence;
    d.vehicle = protocol::kWorldSender;
    d.process = transport::ProcessKind::kTool;
    d.step = s;
    (void)done_w->Write(d);
  };
  std::cerr << "swarmtrack record: recording videography flight '" << sc.name << "' (" << drones << " drones), prefix '"
            << a.transport.topic_prefix << "' -> " << (a.out_path.empty() ? "live view only" : a.out_path) << "\n";

  const auto started = service::Now();
  const auto ready_deadline = started + core::Seconds(a.ready_timeout_s);
  const auto viewer_deadline = started + core::Seconds(a.viewer_wait_s);
  bool ready = false, have_assignment = false, stop_seen = false;
  std::uint64_t stop_step = 0, total = 0;
  auto next_ready = service::Now();
  auto end_from = core::TimePoint::max();
  auto last_data = service::Now();
  std::uint64_t acked = 0;  // steps acknowledged (the next one to acknowledge)
  for (;;) {
    std::size_t got = 0;
    got += Drain(assignment, [&](const protocol::ShotAssignmentPacket& p, std::uint64_t pub, const auto& m) {
      rec.PutAssignment(p, pub, m);
      have_assignment = true;
    });
    got += Drain(target, [&](const protocol::FilmedTargetPacket& p, std::uint64_t pub, const auto& m) {
      rec.PutTarget(p, pub, m);
      if (p.stop) {
        stop_seen = true;
        stop_step = p.step;
      }
    });
    got += Drain(prediction, [&](const protocol::TargetPredictionPacket& p, std::uint64_t pub, const auto& m) {
      rec.PutPrediction(p, pub, m);
    });
    got += Drain(trajectory, [&](const protocol::PredictedTrajectoryPacket& p, std::uint64_t pub, const auto& m) {
      rec.PutTrajectory(p, pub, m);
    });
    total += got;
    const auto now = service::Now();
    if (got > 0) last_data = now;
    if (!ready) {
      const auto matched = [](auto& tp) {
        auto m = tp.reader->MatchedWriters();
        return m.ok() && m.value() >= tp.expected_writers;
      };
      const bool all = matched(assignment) && matched(target) && matched(trajectory) && matched(prediction);
      const bool viewer = a.server == nullptr || a.viewer_wait_s <= 0.0 || now >= viewer_deadline ||
                          a.server->WaitForSubscriber(std::chrono::milliseconds(0));
      if ((all && have_assignment && viewer) || now >= ready_deadline) {
        if (!all || !have_assignment)
          std::cerr << "swarmtrack record: not every expected writer matched; announcing ready anyway\n";
        ready = true;
      }
    }
    // Ready (repeated until the first step is recorded: the world may match this writer late),
    // then step k once its target and every drone's trajectory are recorded.
    if (ready && rec.steps_written() == 0 && now >= next_ready) {
      announce(service::kReadyStep);
      next_ready = now + std::chrono::milliseconds(500);
    }
    while (acked < rec.steps_written()) announce(acked++);
    if (stop_seen && rec.steps_written() > stop_step && end_from == core::TimePoint::max()) end_from = now;
    if (service::StopRequested() && end_from == core::TimePoint::max()) end_from = now;
    if (end_from != core::TimePoint::max() &&
        ((now - last_data > std::chrono::milliseconds(300) && now - end_from > std::chrono::milliseconds(300)) ||
         now - end_from > std::chrono::seconds(3))) {
      break;
    }
    if (got == 0) (void)trajectory.reader->Wait(std::chrono::milliseconds(5));
  }
  const double wall_s = std::chrono::duration<double>(service::Now() - started).count();
  nlohmann::json stats;
  std::uint64_t missed = 0, before_first = 0;
  stats["topics"] = {Stats(assignment, &missed, &before_first), Stats(target, &missed, &before_first),
                     Stats(trajectory, &missed, &before_first), Stats(prediction, &missed, &before_first)};
  stats["messages"] = total;
  stats["missed"] = missed;
  stats["missed_before_first"] = before_first;
  stats["steps"] = rec.steps_written();
  stats["stop_seen"] = stop_seen;
  stats["wall_s"] = wall_s;
  rusage ru{};
  if (getrusage(RUSAGE_SELF, &ru) == 0) {
    stats["cpu_s"] = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
                     1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
  }
  nlohmann::json end{{"recorder", {{"messages", total}, {"missed", missed}, {"missed_before_first", before_first}}}};
  rec.EndRun(wall_s, end.dump());
  if (const core::Status closed = rec.Close(); !closed.ok()) {
    std::cerr << "swarmtrack record: " << closed.error().message << "\n";
    return 1;
  }
  std::cerr << "swarmtrack record: " << total << " messages, " << rec.steps_written() << " steps, missed " << missed
            << " (before the first sample of a writer: " << before_first << "), "
            << (a.out_path.empty() ? "no file" : a.out_path) << "\n";
  stats["file_bytes"] = 0;
  if (!a.out_path.empty()) {
    std::error_code ec;
    const auto bytes = std::filesystem::file_size(a.out_path, ec);
    if (!ec) stats["file_bytes"] = bytes;
  }
  if (a.server != nullptr) {
    const live::ServerStats ls = a.server->stats();
    stats["live_view"] = {{"messages_sent", ls.messages_sent},
                          {"bytes_sent", ls.bytes_sent},
                          {"messages_dropped", ls.messages_dropped},
                          {"clients", ls.clients_connected}};
  }
  if (!a.stats_path.empty()) {
    if (const core::Status written = report::WriteJsonFile(a.stats_path, stats); !written.ok()) {
      std::cerr << "swarmtrack record: " << written.error().message << "\n";
      return 1;
    }
  }
  return 0;
}

}  // namespace swarmtrack::cli
