#pragma once
/// A videography flight (Ray et al. 2021) as an MCAP file that Foxglove opens, the same from the
/// in-process flight (`swarmtrack simulate --record`, fed by FlyTrial's step observer) and from a
/// distributed one (`swarmtrack record`, fed by what it reads on DDS): both feed the same wire
/// packets, so the files have the same channels.
///
///   /swarmtrack/videography/assignment  swarmtrack.wire.ShotAssignment: the planner's assignment
///   /swarmtrack/videography/trajectory  swarmtrack.wire.PredictedTrajectory: per drone and step
///   /swarmtrack/videography/target      swarmtrack.wire.FilmedTarget: per step
///   /scene     foxglove.SceneUpdate: the ellipsoid obstacles, the car (truth), each drone with its
///              camera frustum along its gimbal, its predicted trajectory, its reference point and
///              the x̃ of the shot it films or flies to
///   /tf        foxglove.FrameTransforms: world -> drone_<d>, camera_<d> (optical frame: z along the
///              axis, x right, y down), car
///   /metrics   swarmtrack.viz.VideographyMetrics: ψ/θ/ρ and their errors per drone, MPC solve time
///              and status, budget cuts so far
///   /log       foxglove.Log: start, shot starts and ends, MPC failures, end
///   /run_info  JSON: the scenario's text, --set overrides, trial, duration; at the end steps and
///              wall time, so `swarmtrack report` recomputes the report from the file alone
///
/// Log time of a step's messages = t_k = k dt (ns since the lap start); the assignment at 0.
/// The derived channels of step k are written once the target and every drone's trajectory of k
/// are in (in step order), so they do not depend on the order samples arrive in.

#include <google/protobuf/descriptor.h>

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "swarmtrack/protocol/topic_names.h"
#include "swarmtrack/protocol/videography_packets.h"
#include "swarmtrack/recording/mcap.h"
#include "swarmtrack/recording/sink.h"
#include "swarmtrack/videography/flight.h"
#include "swarmtrack/videography/flight_steps.h"
#include "swarmtrack/videography/scenario.h"

namespace swarmtrack::recording {

// Recording channels of the videography topics (protocol/topic_names.h).
inline const std::string kVideographyAssignmentTopic =
    protocol::topic::Channel(protocol::topic::kVideographyAssignment);
inline const std::string kVideographyTrajectoryTopic =
    protocol::topic::Channel(protocol::topic::kVideographyTrajectory);
inline const std::string kVideographyTargetTopic = protocol::topic::Channel(protocol::topic::kVideographyTarget);
inline const std::string kVideographyPredictionTopic =
    protocol::topic::Channel(protocol::topic::kVideographyTargetPrediction);

/// Where a videography recording came from (/run_info's start record; "paper": "videography").
struct VideographyRunInfo {
  std::string command;  ///< "simulate", "launch", "record"
  std::string scenario_path;
  std::string scenario_toml;      ///< the scenario file's full text
  std::vector<std::string> sets;  ///< --set overrides as given (a --seed is one of them)
  int trial = 0;                  ///< the car's trial lap (simulate's run index)
  double duration_s = 0.0;        ///< --duration (0: the whole lap), s
};

class VideographyRecorder {
 public:
  using Metadata = std::map<std::string, std::string>;
  /// Channel metadata of the wire topics (by MCAP topic, e.g. a DDS recorder's dds_topic and QoS);
  /// call before Open(), which adds every channel.
  void SetWireMetadata(std::map<std::string, Metadata> by_topic) { wire_metadata_ = std::move(by_topic); }
  /// Records into `sink` (not owned; Close() closes it). The sink's error when a channel cannot be
  /// added.
  core::Status Open(MessageSink* sink, const videography::VideographyScenario& scenario,
                    const VideographyRunInfo& info);
  /// One wire sample; `publish_time_ns` e.g. the DDS source timestamp (0: the log time). The
  /// channels exist from Open() on: `metadata` is kept only for a channel not added yet.
  void PutAssignment(const protocol::ShotAssignmentPacket& p, std::uint64_t publish_time_ns, const Metadata& metadata);
  void PutTarget(const protocol::FilmedTargetPacket& p, std::uint64_t publish_time_ns, const Metadata& metadata);
  void PutTrajectory(const protocol::PredictedTrajectoryPacket& p, std::uint64_t publish_time_ns,
                     const Metadata& metadata);
  /// A drone's sensing output (its prediction of the target over the horizon).
  void PutPrediction(const protocol::TargetPredictionPacket& p, std::uint64_t publish_time_ns,
                     const Metadata& metadata);
  /// The packets FlyTrial's step `v` stands for, exactly as the services encode them
  /// (videography/wire.h), put as above: FilmedTarget, every drone's TargetPrediction (its
  /// sensing's, TargetSensing) and PredictedTrajectory.
  void PutFlightStep(const videography::FlightStepView& v);
  /// Steps whose derived channels were written.
  std::uint64_t steps_written() const { return steps_written_; }
  /// A line on /log at the current step's time (foxglove.LogLevel: 1 debug .. 5 fatal).
  void Log(int level, const std::string& text);
  /// The end record of /run_info: steps, wall time, plus `extra` (a JSON object's text, "" none).
  void EndRun(double wall_s, const std::string& extra);
  /// Writes what is pending (a last incomplete step: with the drones there are), the end record,
  /// and closes the sink. The first error of the run, or the sink's now.
  core::Status Close();

 private:
  struct Pending {
    std::optional<protocol::FilmedTargetPacket> target;
    std::map<std::uint32_t, protocol::PredictedTrajectoryPacket> drones;
    std::set<std::uint32_t> predictions;  ///< drones whose TargetPrediction of the step was put
  };
  std::uint16_t WireChannel(const std::string& topic, const google::protobuf::Descriptor* d, const Metadata& metadata);
  void Write(std::uint16_t channel, std::uint64_t log_time_ns, std::uint64_t publish_time_ns, const std::string& bytes);
  void Advance(bool flush);
  void WriteStep(std::uint64_t k, const Pending& p);
  std::uint64_t StepTimeNs(std::uint64_t k) const;

  MessageSink* sink_ = nullptr;
  std::optional<core::Error> error_;  ///< the first write or encoding that failed
  videography::VideographyScenario sc_;
  std::map<std::string, std::uint16_t> schema_ids_, channels_;
  std::map<std::string, Metadata> wire_metadata_;
  std::uint16_t run_info_ = kInvalidChannel, scene_ = kInvalidChannel, tf_ = kInvalidChannel,
                metrics_ = kInvalidChannel, log_ = kInvalidChannel;
  std::vector<videography::DroneSchedule> schedules_;  ///< from the assignment; empty before it
  std::map<std::uint64_t, Pending> pending_;           ///< by step
  std::uint64_t next_step_ = 0;                        ///< the next step the derived channels write
  std::uint64_t steps_written_ = 0;
  std::uint64_t log_time_ns_ = 0;
  std::vector<int> last_shot_;  ///< per drone: the shot filmed at the previous step, -1 none
  std::uint32_t cuts_ = 0, solves_ = 0, failures_ = 0;
  std::uint64_t sequence_target_ = 0;
  std::vector<std::uint64_t> sequence_drone_, sequence_sensing_;
  std::string end_json_;
  std::string command_;
};

/// A videography run recomputed from its recording alone.
struct VideographyRecordedRun {
  videography::VideographyScenario scenario;
  std::string scenario_path;
  std::string command;  ///< what made the file
  int trial = 0;
  double duration_s = 0.0;          ///< as recorded (0: the whole lap)
  double flown_s = 0.0;             ///< the flight's length, s
  std::uint64_t steps = 0;          ///< control steps observed (steps + 1 observations from 0)
  double wall_s = 0.0;              ///< wall time of the recorded run (end record), s; 0 unknown
  videography::TrialResult result;  ///< FlightMetrics over the recorded steps (wall_s as above)
};

/// True when the file's /run_info start record says it is a videography recording.
bool IsVideographyRecording(const McapReader& reader);
/// The flight report from the file: the scenario from /run_info, the schedules from the
/// assignment, per step the target and every drone's state x_k and MPC statistics from the
/// trajectories, fed to FlightMetrics (the flight's own class). An error (ErrorCode::kIncomplete)
/// naming the topic and step when something the report needs is missing or malformed.
core::Result<VideographyRecordedRun> VideographyReportFromRecording(const McapReader& reader);

}  // namespace swarmtrack::recording
