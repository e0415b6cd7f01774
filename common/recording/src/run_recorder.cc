#include "swarmtrack/recording/run_recorder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>

#include "foxglove/FrameTransforms.pb.h"
#include "foxglove_fields.h"
#include "foxglove/Log.pb.h"
#include "foxglove/PosesInFrame.pb.h"
#include "foxglove/SceneUpdate.pb.h"
#include "swarmtrack/recording/protobuf_schema.h"
#include "swarmtrack/recording/wire_proto.h"
#include "swarmtrack/sim/simulation.h"
#include "swarmtrack/viz/Metrics.pb.h"

namespace swarmtrack::recording {

struct RunRecorder::Channels {
  std::uint16_t run_info = 0, vehicle_state = 0, observation = 0, consensus = 0, target_estimate = 0, setpoint = 0,
                ground_truth = 0, scene = 0, tf = 0, estimates = 0, metrics = 0, log = 0;
};

namespace {

constexpr const char* kWorldFrame = "world";
constexpr std::uint16_t kNoChannel = 0xFFFF;

// Distinct colour per vehicle (hue wheel).
void VehicleColor(std::size_t i, double alpha, foxglove::Color* c) {
  const double h = std::fmod(static_cast<double>(i) * 0.618033988749895, 1.0) * 6.0;
  const double x = 1.0 - std::abs(std::fmod(h, 2.0) - 1.0);
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h)) {
    case 0:
      r = 1, g = x;
      break;
    case 1:
      r = x, g = 1;
      break;
    case 2:
      g = 1, b = x;
      break;
    case 3:
      g = x, b = 1;
      break;
    case 4:
      r = x, b = 1;
      break;
    default:
      r = 1, b = x;
      break;
  }
  SetColor(0.2 + 0.8 * r, 0.2 + 0.8 * g, 0.2 + 0.8 * b, alpha, c);
}

void SetPose(double x, double y, double z, double yaw, foxglove::Pose* p) {
  p->mutable_position()->set_x(x);
  p->mutable_position()->set_y(y);
  p->mutable_position()->set_z(z);
  p->mutable_orientation()->set_x(0.0);
  p->mutable_orientation()->set_y(0.0);
  p->mutable_orientation()->set_z(std::sin(yaw / 2.0));
  p->mutable_orientation()->set_w(std::cos(yaw / 2.0));
}

const char* ModeName(int mode) {
  switch (mode) {
    case 0:
      return "patrol";
    case 1:
      return "approach";
    case 2:
      return "track";
    default:
      return "unknown";
  }
}

}  // namespace

RunRecorder::RunRecorder() : ch_(new Channels) {}
RunRecorder::~RunRecorder() { delete ch_; }

core::Status RunRecorder::Open(const std::string& path, const scenario::Scenario& scenario, const RunInfo& info,
                               const WriterOptions& options) {
  own_writer_ = std::make_unique<McapWriter>();
  if (core::Status opened = own_writer_->Open(path, options); !opened.ok()) return opened;
  return Open(own_writer_.get(), scenario, info);
}

core::Status RunRecorder::Open(MessageSink* sink, const scenario::Scenario& scenario, const RunInfo& info) {
  scenario_ = scenario;
  sink_ = sink;
  command_ = "swarmtrack " + info.command;
  std::map<std::string, std::uint16_t>& schema_ids = schema_ids_;
  std::optional<core::Error> failed;  // the first error of a schema or channel
  auto schema = [&](const google::protobuf::Descriptor* d) -> std::uint16_t {
    auto it = schema_ids.find(d->full_name());
    if (it != schema_ids.end()) return it->second;
    auto id = sink_->AddSchema(d->full_name(), "protobuf", FileDescriptorSetOf(d));
    if (!id) {
      failed = id.error();
      return 0;
    }
    schema_ids[d->full_name()] = *id;
    return *id;
  };
  auto channel = [&](const std::string& topic, const google::protobuf::Descriptor* d) -> std::uint16_t {
    if (failed) return kInvalidChannel;
    const std::uint16_t s = schema(d);
    if (failed) return kInvalidChannel;
    auto c = sink_->AddChannel(topic, "protobuf", s, {});
    if (!c) {
      failed = c.error();
      return kInvalidChannel;
    }
    return *c;
  };
  auto run_info = sink_->AddChannel(kRunInfoTopic, "json", 0, {});
  if (!run_info) return run_info.error();
  ch_->run_info = *run_info;
  if (wire_channels_) {
    ch_->vehicle_state =
        channel(protocol::topic::Channel(protocol::topic::kVehicleState), wire::VehicleState::descriptor());
    ch_->observation =
        channel(protocol::topic::Channel(protocol::topic::kObservation), wire::Observation::descriptor());
    ch_->consensus = channel(protocol::topic::Channel(protocol::topic::kConsensus), wire::Consensus::descriptor());
    ch_->target_estimate = channel(kTargetEstimateTopic, wire::TargetEstimate::descriptor());
    ch_->setpoint = channel(protocol::topic::Channel(protocol::topic::kSetpoint), wire::Setpoint::descriptor());
    ch_->ground_truth = channel(kGroundTruthTopic, wire::GroundTruth::descriptor());
  } else {
    ch_->vehicle_state = ch_->observation = ch_->consensus = ch_->target_estimate = ch_->setpoint = ch_->ground_truth =
        kNoChannel;
  }
  ch_->scene = channel("/scene", foxglove::SceneUpdate::descriptor());
  ch_->tf = channel("/tf", foxglove::FrameTransforms::descriptor());
  ch_->estimates = channel("/target/estimates", foxglove::PosesInFrame::descriptor());
  ch_->metrics = channel(kMetricsTopic, viz::StepMetrics::descriptor());
  ch_->log = channel("/log", foxglove::Log::descriptor());
  if (failed) return *failed;
  nlohmann::json j;
  j["kind"] = "start";
  j["command"] = info.command;
  j["scenario_path"] = info.scenario_path;
  j["scenario_toml"] = info.scenario_toml;
  j["sets"] = info.sets;
  j["seed"] = info.seed;
  j["run_index"] = info.run_index;
  j["scenario"] = scenario.name;
  j["vehicles"] = scenario.vehicles;
  j["dt_s"] = scenario.dt_s;
  if (core::Status written = sink_->Write(ch_->run_info, 0, 0, j.dump()); !written.ok()) return written;
  last_mode_.assign(static_cast<std::size_t>(scenario.vehicles), -1);
  estimates_.assign(static_cast<std::size_t>(scenario.vehicles), estimation::TargetEstimate{});
  Log(foxglove::INFO, "run of '" + scenario.name + "' (" + std::to_string(scenario.vehicles) + " vehicles, seed " +
                          std::to_string(info.seed) + ", run " + std::to_string(info.run_index) + ")");
  if (error_) return *error_;
  return core::Status::Ok();
}

void RunRecorder::PutWire(const std::string& topic, const google::protobuf::Descriptor* schema,
                          const std::string& bytes, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                          const std::map<std::string, std::string>& metadata) {
  if (error_ || sink_ == nullptr) return;
  auto it = wire_topics_.find(topic);
  if (it == wire_topics_.end()) {
    auto s = schema_ids_.find(schema->full_name());
    if (s == schema_ids_.end()) {
      auto id = sink_->AddSchema(schema->full_name(), "protobuf", FileDescriptorSetOf(schema));
      if (!id) {
        error_ = id.error();
        return;
      }
      s = schema_ids_.emplace(schema->full_name(), *id).first;
    }
    auto c = sink_->AddChannel(topic, "protobuf", s->second, metadata);
    if (!c) {
      error_ = c.error();
      return;
    }
    it = wire_topics_.emplace(topic, *c).first;
  }
  if (core::Status written = sink_->Write(it->second, log_time_ns, publish_time_ns, bytes); !written.ok())
    error_ = written.error();
}

void RunRecorder::EndRun(std::uint64_t steps, double wall_s, const std::string& extra) {
  nlohmann::json j;
  if (!extra.empty()) {
    j = nlohmann::json::parse(extra, nullptr, /*allow_exceptions=*/false);
    if (!j.is_object()) j = nlohmann::json::object();
  }
  j["kind"] = "end";
  j["steps"] = steps;
  j["wall_s"] = wall_s;
  end_json_ = j.dump();
  Log(foxglove::INFO, "run ended after " + std::to_string(steps) + " steps");
}

void RunRecorder::Put(std::uint16_t channel, const std::string& bytes) {
  if (error_ || sink_ == nullptr) return;
  if (channel == kNoChannel) return;  // a wire channel that was not opened (PutWire mode)
  if (core::Status written = sink_->Write(channel, log_time_ns_, log_time_ns_, bytes); !written.ok())
    error_ = written.error();
}

void RunRecorder::Log(int level, const std::string& text) {
  foxglove::Log l;
  SetTime(log_time_ns_, l.mutable_timestamp());
  l.set_level(static_cast<foxglove::LogLevel>(level));
  l.set_message(text);
  l.set_name(command_);
  Put(ch_->log, l.SerializeAsString());
}

void RunRecorder::OnStepBegin(std::uint64_t step, double time_s, const target::TargetState& target,
                              const std::vector<sim::VehicleTruthView>& vehicles) {
  if (step == 0) wall_.Restart();
  step_ = step;
  time_s_ = time_s;
  log_time_ns_ = static_cast<std::uint64_t>(std::llround(std::max(0.0, time_s) * 1e9));
  target_ = target;
  truth_ = vehicles;
  links_.clear();
  wire::GroundTruth g;
  g.mutable_header()->set_sender(protocol::kWorldSender);
  g.mutable_header()->set_sequence(++world_sequence_);
  g.mutable_header()->set_stamp_ns(static_cast<std::int64_t>(log_time_ns_));
  g.set_step(step);
  g.set_sim_time_s(time_s);
  g.set_target_count(1);
  auto* t = g.add_targets();
  t->set_id(0);
  t->add_position(target.position.x());
  t->add_position(target.position.y());
  t->add_velocity(target.velocity.x());
  t->add_velocity(target.velocity.y());
  g.set_vehicle_count(static_cast<std::uint32_t>(vehicles.size()));
  for (const auto& v : vehicles) {
    auto* out = g.add_vehicles();
    out->set_vehicle(v.id);
    for (int i = 0; i < 3; ++i) out->add_position(v.position(i));
    for (int i = 0; i < 3; ++i) out->add_velocity(v.velocity(i));
    out->set_yaw_rad(v.camera_yaw_rad);
  }
  Put(ch_->ground_truth, g.SerializeAsString());
}

void RunRecorder::OnObservation(VehicleId id, const sensing::SensorReading& reading) {
  protocol::ObservationPacket p;
  p.header.sender = id;
  p.header.sequence = step_ + 1;  // one sample per step from each sensing process
  p.header.stamp_ns = static_cast<std::int64_t>(log_time_ns_);
  p.step = step_;
  p.target_visible = reading.target_visible;
  p.bearing_rad = reading.bearing_rad;
  p.yaw_rad = reading.yaw_rad;
  p.gps_position = reading.gps_position;
  wire::Observation m;
  ToProto(p, &m);
  Put(ch_->observation, m.SerializeAsString());
}

void RunRecorder::OnVehicleState(const protocol::VehicleStatePacket& packet) {
  wire::VehicleState m;
  ToProto(packet, &m);
  if (m.header().stamp_ns() == 0) m.mutable_header()->set_stamp_ns(static_cast<std::int64_t>(log_time_ns_));
  Put(ch_->vehicle_state, m.SerializeAsString());
}

void RunRecorder::OnConsensus(const protocol::ConsensusPacket& packet) {
  wire::Consensus m;
  ToProto(packet, &m);
  if (m.header().stamp_ns() == 0) m.mutable_header()->set_stamp_ns(static_cast<std::int64_t>(log_time_ns_));
  Put(ch_->consensus, m.SerializeAsString());
}

void RunRecorder::OnDelivered(sim::Channel channel, VehicleId from, VehicleId to) {
  if (channel == sim::Channel::kConsensus) links_.emplace_back(std::min(from, to), std::max(from, to));
}

void RunRecorder::OnEstimate(VehicleId id, const estimation::TargetEstimate& estimate) {
  if (id < estimates_.size()) estimates_[id] = estimate;
  protocol::TargetEstimatePacket p;
  p.header.sender = id;
  p.header.sequence = step_ + 1;
  p.header.stamp_ns = static_cast<std::int64_t>(log_time_ns_);
  p.target = 0;
  p.step = step_;
  p.valid = estimate.valid;
  p.stage = estimate.valid ? estimate.stage : protocol::FlightMode::kPatrol;
  p.position = estimate.position;
  p.velocity = estimate.velocity;
  p.covariance = estimate.covariance;
  wire::TargetEstimate m;
  ToProto(p, &m);
  Put(ch_->target_estimate, m.SerializeAsString());
  const int mode = static_cast<int>(p.stage);
  if (id < last_mode_.size() && last_mode_[id] != mode) {
    if (last_mode_[id] >= 0) {
      Log(foxglove::INFO, "vehicle " + std::to_string(id) + ": " + ModeName(last_mode_[id]) + " -> " + ModeName(mode) +
                              " at t = " + std::to_string(time_s_) + " s");
    }
    last_mode_[id] = mode;
  }
}

void RunRecorder::OnSetpoint(VehicleId id, const control::Setpoint& sp) {
  wire::Setpoint m;
  m.set_vehicle(id);
  m.mutable_header()->set_sender(id);
  m.mutable_header()->set_sequence(step_ + 1);
  m.mutable_header()->set_stamp_ns(static_cast<std::int64_t>(log_time_ns_));
  m.set_step(step_);
  for (int i = 0; i < 3; ++i) m.add_position(sp.position(i));
  for (int i = 0; i < 3; ++i) m.add_velocity(sp.velocity(i));
  m.set_yaw_rad(std::nan(""));  // the simulated gimbal follows look_at
  m.set_yaw_rate_rad_s(std::nan(""));
  m.add_look_at(sp.look_at.x());
  m.add_look_at(sp.look_at.y());
  Put(ch_->setpoint, m.SerializeAsString());
}

void RunRecorder::WriteScene() {
  foxglove::SceneUpdate scene;
  foxglove::FrameTransforms tf;
  foxglove::PosesInFrame poses;
  SetTime(log_time_ns_, poses.mutable_timestamp());
  poses.set_frame_id(kWorldFrame);
  const double alt = scenario_.orbit.altitude_m;
  for (std::size_t i = 0; i < truth_.size(); ++i) {
    const auto& v = truth_[i];
    const auto& est = i < estimates_.size() ? estimates_[i] : estimation::TargetEstimate{};
    const int mode = est.valid ? static_cast<int>(est.stage) : 0;
    auto* e = scene.add_entities();
    SetTime(log_time_ns_, e->mutable_timestamp());
    e->set_frame_id(kWorldFrame);
    e->set_id("vehicle/" + std::to_string(v.id));
    auto* kv = e->add_metadata();
    kv->set_key("mode");
    kv->set_value(ModeName(mode));
    auto* body = e->add_spheres();
    SetPose(v.position.x(), v.position.y(), v.position.z(), 0.0, body->mutable_pose());
    body->mutable_size()->set_x(2.0);
    body->mutable_size()->set_y(2.0);
    body->mutable_size()->set_z(1.0);
    VehicleColor(i, 1.0, body->mutable_color());
    auto* camera = e->add_arrows();  // camera heading
    SetPose(v.position.x(), v.position.y(), v.position.z(), v.camera_yaw_rad, camera->mutable_pose());
    camera->set_shaft_length(4.0);
    camera->set_shaft_diameter(0.3);
    camera->set_head_length(1.5);
    camera->set_head_diameter(0.9);
    if (mode == 2)
      SetColor(0.1, 0.8, 0.1, 1.0, camera->mutable_color());
    else if (mode == 1)
      SetColor(1.0, 0.7, 0.0, 1.0, camera->mutable_color());
    else
      SetColor(0.6, 0.6, 0.6, 1.0, camera->mutable_color());
    auto* label = e->add_texts();
    SetPose(v.position.x(), v.position.y(), v.position.z() + 3.0, 0.0, label->mutable_pose());
    label->set_billboard(true);
    label->set_font_size(14.0);
    label->set_scale_invariant(true);
    SetColor(1, 1, 1, 1, label->mutable_color());
    label->set_text("v" + std::to_string(v.id) + " " + ModeName(mode));
    if (est.valid) {
      auto* mark = e->add_spheres();  // this vehicle's estimate of the target
      SetPose(est.position.x(), est.position.y(), 0.0, 0.0, mark->mutable_pose());
      mark->mutable_size()->set_x(1.0);
      mark->mutable_size()->set_y(1.0);
      mark->mutable_size()->set_z(1.0);
      VehicleColor(i, 0.9, mark->mutable_color());
      auto* orbit = e->add_cylinders();  // the orbit it flies: a flat ring around its estimate
      SetPose(est.position.x(), est.position.y(), alt, 0.0, orbit->mutable_pose());
      orbit->mutable_size()->set_x(2.0 * scenario_.orbit.radius_m);
      orbit->mutable_size()->set_y(2.0 * scenario_.orbit.radius_m);
      orbit->mutable_size()->set_z(0.05);
      orbit->set_bottom_scale(1.0);
      orbit->set_top_scale(1.0);
      VehicleColor(i, 0.12, orbit->mutable_color());
      SetPose(est.position.x(), est.position.y(), 0.0, 0.0, poses.add_poses());
    }
    auto* t = tf.add_transforms();
    SetTime(log_time_ns_, t->mutable_timestamp());
    t->set_parent_frame_id(kWorldFrame);
    t->set_child_frame_id("vehicle_" + std::to_string(v.id));
    t->mutable_translation()->set_x(v.position.x());
    t->mutable_translation()->set_y(v.position.y());
    t->mutable_translation()->set_z(v.position.z());
    t->mutable_rotation()->set_z(std::sin(v.camera_yaw_rad / 2.0));
    t->mutable_rotation()->set_w(std::cos(v.camera_yaw_rad / 2.0));
  }
  {
    auto* e = scene.add_entities();
    SetTime(log_time_ns_, e->mutable_timestamp());
    e->set_frame_id(kWorldFrame);
    e->set_id("target/truth");
    auto* c = e->add_cylinders();
    SetPose(target_.position.x(), target_.position.y(), 0.5, 0.0, c->mutable_pose());
    c->mutable_size()->set_x(1.5);
    c->mutable_size()->set_y(1.5);
    c->mutable_size()->set_z(1.0);
    c->set_bottom_scale(1.0);
    c->set_top_scale(1.0);
    SetColor(0.9, 0.1, 0.1, 1.0, c->mutable_color());
  }
  {
    // Radio links that delivered consensus this step (each undirected pair once).
    std::sort(links_.begin(), links_.end());
    links_.erase(std::unique(links_.begin(), links_.end()), links_.end());
    auto* e = scene.add_entities();
    SetTime(log_time_ns_, e->mutable_timestamp());
    e->set_frame_id(kWorldFrame);
    e->set_id("radio/links");
    auto* line = e->add_lines();
    line->set_type(foxglove::LinePrimitive::LINE_LIST);
    SetPose(0, 0, 0, 0, line->mutable_pose());
    line->set_thickness(0.2);
    line->set_scale_invariant(false);
    SetColor(0.3, 0.6, 1.0, 0.6, line->mutable_color());
    for (const auto& [a, b] : links_) {
      if (a >= truth_.size() || b >= truth_.size()) continue;
      for (VehicleId k : {a, b}) {
        auto* p = line->add_points();
        p->set_x(truth_[k].position.x());
        p->set_y(truth_[k].position.y());
        p->set_z(truth_[k].position.z());
      }
    }
  }
  Put(ch_->scene, scene.SerializeAsString());
  Put(ch_->tf, tf.SerializeAsString());
  Put(ch_->estimates, poses.SerializeAsString());
}

void RunRecorder::OnStepEnd(std::uint64_t step) {
  WriteScene();
  viz::StepMetrics m;
  m.set_step(step);
  m.set_sim_time_s(time_s_);
  double sum = 0.0;
  int count = 0;
  double max_circle = 0.0;
  double disagreement = 0.0;
  for (std::size_t i = 0; i < truth_.size(); ++i) {
    const auto& est = i < estimates_.size() ? estimates_[i] : estimation::TargetEstimate{};
    max_circle = std::max(
        max_circle, std::abs((truth_[i].position.head<2>() - target_.position).norm() - scenario_.orbit.radius_m));
    if (!est.valid) {
      m.add_vehicle_error_m(std::nan(""));
      continue;
    }
    const double err = (est.position - target_.position).norm();
    m.add_vehicle_error_m(err);
    sum += err * err;
    ++count;
    for (std::size_t j = 0; j < i; ++j) {
      if (j < estimates_.size() && estimates_[j].valid) {
        disagreement = std::max(disagreement, (estimates_[j].position - est.position).norm());
      }
    }
  }
  m.set_team_error_m(count > 0 ? std::sqrt(sum / count) : std::nan(""));
  m.set_max_circle_distance_m(max_circle);
  m.set_squared_error_sum_m2(sum);
  m.set_estimating(static_cast<std::uint32_t>(count));
  m.set_consensus_disagreement_m(count > 1 ? disagreement : std::nan(""));
  m.set_links_delivered(static_cast<std::uint32_t>(links_.size()));
  Put(ch_->metrics, m.SerializeAsString());
}

void RunRecorder::OnRunEnd(const sim::Simulation& simulation) {
  const sim::LinkCounters t = simulation.radio().Totals();
  nlohmann::json j;
  j["kind"] = "end";
  j["steps"] = simulation.step();
  j["radio"] = {{"delivered", t.delivered}, {"dropped_range", t.dropped_range}, {"dropped_loss", t.dropped_loss}};
  if (simulation.scenario().radio.has_delay()) {  // as simulate's report: only then
    j["radio"]["late"] = t.late;
    j["radio"]["late_states"] = t.late_states;
  }
  j["unused_consensus_packets"] = simulation.unused_packets();
  j["wall_s"] = wall_.ElapsedSeconds();
  end_json_ = j.dump();
  Log(foxglove::INFO, "run ended after " + std::to_string(simulation.step()) + " steps");
}

core::Status RunRecorder::Close() {
  if (sink_ == nullptr) return error_ ? *error_ : MakeError(ErrorCode::kUsage, "recorder is not open");
  if (!end_json_.empty()) Put(ch_->run_info, end_json_);
  MessageSink* sink = sink_;
  sink_ = nullptr;
  if (error_) {
    (void)sink->Close();  // the run's first error is the one to report
    return *error_;
  }
  return sink->Close();
}

}  // namespace swarmtrack::recording
