#include "swarmtrack/recording/run_report.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "swarmtrack/msg/Estimation.pb.h"
#include "swarmtrack/msg/System.pb.h"
#include "swarmtrack/recording/run_recorder.h"
#include "swarmtrack/sim/simulation.h"

namespace swarmtrack::recording {
namespace {

bool CheckSchema(const McapReader& r, std::optional<std::uint16_t> channel, const std::string& topic,
                 const std::string& schema, std::string* why) {
  if (!channel) {
    *why = "recording has no " + topic + " channel";
    return false;
  }
  const auto& c = r.channels().at(*channel);
  auto s = r.schemas().find(c.schema_id);
  if (c.message_encoding != "protobuf" || s == r.schemas().end() || s->second.name != schema) {
    *why = topic + ": expected protobuf " + schema;
    return false;
  }
  return true;
}

// The report, its reason in `why` when the recording lacks what it needs.
bool Report(const McapReader& reader, RecordedRun* out, std::string* why) {
  const auto info_ch = reader.ChannelId(kRunInfoTopic);
  const auto truth_ch = reader.ChannelId(kGroundTruthTopic);
  const auto est_ch = reader.ChannelId(kTargetEstimateTopic);
  if (!info_ch) {
    *why = std::string("recording has no ") + kRunInfoTopic + " channel (not written by swarmtrack simulate --record?)";
    return false;
  }
  if (!CheckSchema(reader, truth_ch, kGroundTruthTopic, "swarmtrack.wire.GroundTruth", why) ||
      !CheckSchema(reader, est_ch, kTargetEstimateTopic, "swarmtrack.wire.TargetEstimate", why)) {
    return false;
  }
  nlohmann::json start, end;
  for (const auto& m : reader.messages()) {
    if (m.channel_id != info_ch) continue;
    nlohmann::json j = nlohmann::json::parse(m.data, nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
      *why = std::string(kRunInfoTopic) + ": a message is not a JSON object";
      return false;
    }
    if (j.value("kind", "") == "start") start = j;
    if (j.value("kind", "") == "end") end = j;
  }
  if (start.is_null()) {
    *why = std::string(kRunInfoTopic) + ": no start record";
    return false;
  }
  std::vector<scenario::Override> overrides;
  for (const auto& s : start.value("sets", std::vector<std::string>{})) {
    auto o = scenario::ParseOverride(s);
    if (!o) return (*why = o.error().message, false);
    overrides.push_back(std::move(o).value());
  }
  out->scenario_path = start.value("scenario_path", "");
  auto parsed =
      scenario::ParseScenario(start.value("scenario_toml", ""), out->scenario_path + " (recorded)", overrides);
  if (!parsed) {
    const std::vector<std::string> errors = parsed.error().Lines();
    *why = "recorded scenario: " + (errors.empty() ? std::string("invalid") : errors.front());
    return false;
  }
  out->scenario = std::move(parsed).value();
  const scenario::Scenario& sc = out->scenario;
  const std::size_t n = static_cast<std::size_t>(sc.vehicles);

  // Estimates by step, then one ErrorSeries row per ground-truth step (the simulator's order).
  std::map<std::uint64_t, std::vector<sim::VehicleSample>> by_step;
  std::map<std::uint64_t, std::vector<std::uint8_t>> modes;
  wire::TargetEstimate e;
  wire::GroundTruth g;
  for (const auto& m : reader.messages()) {
    if (m.channel_id != est_ch) continue;
    if (!e.ParseFromString(m.data) || e.position_size() != 2) {
      *why = std::string(kTargetEstimateTopic) + ": undecodable message (sequence " + std::to_string(m.sequence) + ")";
      return false;
    }
    if (e.vehicle() >= n) {
      *why = std::string(kTargetEstimateTopic) + ": unknown vehicle " + std::to_string(e.vehicle()) + " at step " +
             std::to_string(e.step());
      return false;
    }
    auto& row = by_step[e.step()];
    auto& mode = modes[e.step()];
    row.resize(n);
    mode.resize(n, 0);
    row[e.vehicle()].has_estimate = e.valid();
    if (e.valid()) row[e.vehicle()].estimate = Vec2(e.position(0), e.position(1));
    mode[e.vehicle()] = static_cast<std::uint8_t>(e.valid() ? e.stage() : 0);
  }
  for (const auto& m : reader.messages()) {
    if (m.channel_id != truth_ch) continue;
    if (!g.ParseFromString(m.data) || g.targets_size() < 1 || g.targets(0).position_size() != 2 ||
        static_cast<std::size_t>(g.vehicles_size()) != n) {
      *why = std::string(kGroundTruthTopic) + ": undecodable or incomplete message (sequence " +
             std::to_string(m.sequence) + ")";
      return false;
    }
    auto it = by_step.find(g.step());
    if (it == by_step.end()) {
      *why = std::string(kTargetEstimateTopic) + ": no estimates for step " + std::to_string(g.step());
      return false;
    }
    std::vector<sim::VehicleSample>& row = it->second;
    std::vector<Vec2> positions, estimates;
    for (const auto& v : g.vehicles()) {
      if (v.vehicle() >= n || v.position_size() != 3) {
        *why = std::string(kGroundTruthTopic) + ": bad vehicle entry at step " + std::to_string(g.step());
        return false;
      }
      row[v.vehicle()].true_position = Vec2(v.position(0), v.position(1));
    }
    const Vec2 target(g.targets(0).position(0), g.targets(0).position(1));
    const double t = static_cast<double>(g.step()) * sc.dt_s;
    sim::AppendStep(t, target, sc.orbit.radius_m, row, &out->errors);
    out->trace.time_s.push_back(t);
    out->trace.target.push_back(target);
    for (const auto& s : row) {
      positions.push_back(s.true_position);
      estimates.push_back(s.has_estimate ? s.estimate : Vec2::Constant(kNaN));
    }
    out->trace.vehicle_position.push_back(std::move(positions));
    out->trace.estimate.push_back(std::move(estimates));
    out->trace.mode.push_back(modes[g.step()]);
  }
  if (out->errors.time_s.empty()) {
    *why = std::string(kGroundTruthTopic) + ": no messages";
    return false;
  }
  const sim::RunMetrics metrics = sim::ComputeRunMetrics(sc, out->errors);
  sim::BatchReport& r = out->report;
  r = sim::BatchReport{};
  r.scenario = sc.name;
  r.runs = 1;
  r.seed = start.value("seed", std::uint64_t{0});
  r.vehicles = sc.vehicles;
  r.estimator = estimation::ToString(sc.estimator.kind);
  r.per_run.push_back(metrics);
  r.rmse_m = metrics.rmse_m;
  r.rmse_std_m = std::isfinite(metrics.rmse_m) ? 0.0 : kNaN;
  r.converged_fraction = metrics.converged ? 1.0 : 0.0;
  r.convergence_time_s = metrics.converged ? metrics.convergence_time_s : kNaN;
  r.steady_state_time_s = sim::Median({metrics.steady_state_time_s});
  if (end.is_object()) {
    const auto radio = end.value("radio", nlohmann::json::object());
    r.radio.delivered = radio.value("delivered", std::uint64_t{0});
    r.radio.dropped_range = radio.value("dropped_range", std::uint64_t{0});
    r.radio.dropped_loss = radio.value("dropped_loss", std::uint64_t{0});
    r.radio_delay = radio.contains("late");  // written only for a run with a radio delay
    r.radio.late = radio.value("late", std::uint64_t{0});
    r.radio.late_states = radio.value("late_states", std::uint64_t{0});
    r.unused_packets = end.value("unused_consensus_packets", std::uint64_t{0});
    r.wall_s = end.value("wall_s", 0.0);
    r.speed_x_realtime = r.wall_s > 0.0 ? metrics.simulated_s / r.wall_s : 0.0;
  }
  return true;
}

}  // namespace

core::Result<RecordedRun> ReportFromRecording(const McapReader& reader) {
  RecordedRun run;
  std::string why;
  if (!Report(reader, &run, &why)) return MakeError(ErrorCode::kIncomplete, why);
  return run;
}

}  // namespace swarmtrack::recording
