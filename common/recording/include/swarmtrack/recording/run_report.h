#pragma once
/// The run report of `swarmtrack simulate` recomputed from a recording alone (RunRecorder's file):
/// the scenario from /run_info, the target's truth and the vehicles' true positions from
/// /swarmtrack/ground_truth, each vehicle's estimate from /swarmtrack/target_estimate, and the
/// radio totals from the end record of /run_info.

#include <string>

#include "swarmtrack/recording/mcap.h"
#include "swarmtrack/scenario/scenario.h"
#include "swarmtrack/sim/metrics.h"

namespace swarmtrack::recording {

struct RecordedRun {
  scenario::Scenario scenario;
  std::string scenario_path;
  sim::BatchReport report;  ///< one run; wall_s and speed_x_realtime are those of the recording
  sim::ErrorSeries errors;
  sim::Trace trace;
};

/// The run, or an error (ErrorCode::kIncomplete) naming the topic and step when the recording
/// lacks what the report needs or carries something malformed (unknown vehicle, missing step,
/// undecodable message).
core::Result<RecordedRun> ReportFromRecording(const McapReader& reader);

}  // namespace swarmtrack::recording
