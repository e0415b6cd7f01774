#pragma once
/// A run of the in-process simulator as an MCAP file that Foxglove opens (all Protobuf, schemas
/// embedded):
///
///   /swarmtrack/vehicle_state, /swarmtrack/observation, /swarmtrack/consensus,
///   /swarmtrack/target_estimate, /swarmtrack/setpoint, /swarmtrack/ground_truth
///       the wire messages the services would exchange (swarmtrack.msg.*, mirrors of idl/)
///   /scene     foxglove.SceneUpdate: vehicles (coloured by flight mode), camera headings, each
///              vehicle's orbit around its estimate, the target's truth and each estimate, the
///              radio links that delivered consensus packets in the step
///   /tf        foxglove.FrameTransforms: world -> vehicle_<i> (position and camera heading)
///   /target/estimates  foxglove.PosesInFrame: every vehicle's estimate of the target
///   /metrics   swarmtrack.viz.StepMetrics: errors and consensus disagreement per step
///   /log       foxglove.Log: start, flight-mode changes, end of run
///   /run_info  JSON: the scenario (its TOML text and --set overrides), seeds, and at the end the
///              radio totals, so `swarmtrack report` can recompute the report from the file alone
///
/// Log time of every message = simulation time of its step (ns since the run started).

#include <google/protobuf/descriptor.h>

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "swarmtrack/core/clock.h"
#include "swarmtrack/protocol/topic_names.h"
#include "swarmtrack/recording/mcap.h"
#include "swarmtrack/recording/sink.h"
#include "swarmtrack/scenario/scenario.h"
#include "swarmtrack/sim/step_observer.h"

namespace swarmtrack::recording {

/// What the recording says about where the run came from.
struct RunInfo {
  std::string scenario_path;
  std::string scenario_toml;      ///< full text of the scenario file
  std::vector<std::string> sets;  ///< --set overrides, as given
  std::uint64_t seed = 0;         ///< root seed
  int run_index = 0;              ///< Monte-Carlo run index (run seed = RunSeed(seed, index))
  std::string command;            ///< e.g. "simulate"
};

/// Topic names (shared with the reader side).
inline constexpr const char* kRunInfoTopic = "/run_info";
inline const std::string kGroundTruthTopic = protocol::topic::Channel(protocol::topic::kGroundTruth);
inline const std::string kTargetEstimateTopic = protocol::topic::Channel(protocol::topic::kTargetEstimate);
inline constexpr const char* kMetricsTopic = "/metrics";

class RunRecorder : public sim::StepObserver {
 public:
  RunRecorder();
  ~RunRecorder() override;
  RunRecorder(const RunRecorder&) = delete;
  RunRecorder& operator=(const RunRecorder&) = delete;

  /// With `wire_channels` false the On* calls write only the derived channels (/scene, /tf,
  /// /target/estimates, /metrics, /log, /run_info) and the wire messages come through PutWire() as
  /// they were received (a DDS recorder: `swarmtrack record`). Call before Open().
  void SetWireChannels(bool wire_channels) { wire_channels_ = wire_channels; }
  /// Records into a new MCAP file at `path`.
  core::Status Open(const std::string& path, const scenario::Scenario& scenario, const RunInfo& info,
                    const WriterOptions& options);
  /// Records into `sink` (not owned; e.g. a TeeSink of a file and a live server), which Close()
  /// closes. The sink's error when a channel cannot be added.
  core::Status Open(MessageSink* sink, const scenario::Scenario& scenario, const RunInfo& info);
  /// One received wire message on `topic` (its channel is added on first use, with `schema` and
  /// `metadata`). Log time = `log_time_ns`, publish time = `publish_time_ns` (e.g. the DDS source
  /// timestamp). Errors are kept for Close().
  void PutWire(const std::string& topic, const google::protobuf::Descriptor* schema, const std::string& bytes,
               std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
               const std::map<std::string, std::string>& metadata);
  /// Simulation time the derived channels and Log() use until the next OnStepBegin(), ns.
  void SetLogTime(std::uint64_t log_time_ns) { log_time_ns_ = log_time_ns; }
  /// A line on /log at the current log time (foxglove.LogLevel value: 1 debug .. 5 fatal).
  void Log(int level, const std::string& text);
  /// The end-of-run record for a run without an in-process Simulation (no radio totals): steps
  /// done and wall time, plus `extra` (a JSON object's text, "" none) merged into it.
  void EndRun(std::uint64_t steps, double wall_s, const std::string& extra);
  /// Writes the end-of-run record and the summary. The first error if any write failed during the
  /// run, or the sink's now.
  core::Status Close();
  /// The file's statistics when opened with a path (empty otherwise).
  const Statistics& statistics() const { return own_writer_ ? own_writer_->statistics() : no_statistics_; }

  void OnStepBegin(std::uint64_t step, double time_s, const target::TargetState& target,
                   const std::vector<sim::VehicleTruthView>& vehicles) override;
  void OnObservation(VehicleId id, const sensing::SensorReading& reading) override;
  void OnVehicleState(const protocol::VehicleStatePacket& packet) override;
  void OnConsensus(const protocol::ConsensusPacket& packet) override;
  void OnDelivered(sim::Channel channel, VehicleId from, VehicleId to) override;
  void OnEstimate(VehicleId id, const estimation::TargetEstimate& estimate) override;
  void OnSetpoint(VehicleId id, const control::Setpoint& setpoint) override;
  void OnStepEnd(std::uint64_t step) override;
  void OnRunEnd(const sim::Simulation& simulation) override;

 private:
  struct Channels;
  void Put(std::uint16_t channel, const std::string& bytes);
  void WriteScene();

  std::unique_ptr<McapWriter> own_writer_;  ///< Open(path): the file
  MessageSink* sink_ = nullptr;             ///< where messages go; null when not open
  Statistics no_statistics_;
  std::optional<core::Error> error_;  ///< the first write that failed
  scenario::Scenario scenario_;
  Channels* ch_ = nullptr;
  std::uint64_t step_ = 0;
  double time_s_ = 0.0;
  std::uint64_t log_time_ns_ = 0;
  target::TargetState target_;
  std::vector<sim::VehicleTruthView> truth_;
  std::vector<estimation::TargetEstimate> estimates_;
  std::vector<int> last_mode_;
  std::vector<std::pair<VehicleId, VehicleId>> links_;  ///< consensus deliveries this step
  std::map<VehicleId, std::uint64_t> sequence_;         ///< per-vehicle writer counters of made-up packets
  std::uint64_t world_sequence_ = 0;
  std::string end_json_;
  core::Stopwatch wall_;  ///< restarted at step 0
  bool wire_channels_ = true;
  std::string command_ = "swarmtrack simulate";       ///< /log name
  std::map<std::string, std::uint16_t> wire_topics_;  ///< PutWire channels by topic
  std::map<std::string, std::uint16_t> schema_ids_;   ///< schemas by full name
};

}  // namespace swarmtrack::recording
