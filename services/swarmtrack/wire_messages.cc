#include "wire_messages.h"

#include <algorithm>
#include <limits>

namespace swarmtrack::cli {
namespace {

using transport::ClockTickPacket;
using transport::GroundTruthPacket;
using transport::HeartbeatPacket;
using transport::SetpointPacket;
using transport::StepDonePacket;

template <typename Vec, typename Repeated>
void PutVec(const Vec& v, Repeated* out) {
  for (Eigen::Index i = 0; i < v.size(); ++i) out->Add(v(i));
}

template <typename T>
bool Narrow(std::uint64_t v, const char* field, T* out, std::string* why) {
  if (v > std::numeric_limits<T>::max()) {
    *why = std::string(field) + ": " + std::to_string(v) + " is beyond its wire type";
    return false;
  }
  *out = static_cast<T>(v);
  return true;
}

bool Process(std::uint32_t v, transport::ProcessKind* out, std::string* why) {
  if (v > transport::kMaxProcessKind) return (*why = "process: unknown kind " + std::to_string(v), false);
  *out = static_cast<transport::ProcessKind>(v);
  return true;
}

}  // namespace

void ToProto(const GroundTruthPacket& in, wire::GroundTruth* out) {
  recording::ToProto(in.header, out->mutable_header());
  out->set_step(in.step);
  out->set_sim_time_s(in.sim_time_s);
  out->set_target_count(in.target_count);
  for (std::size_t i = 0; i < std::min<std::size_t>(in.target_count, in.targets.size()); ++i) {
    auto* t = out->add_targets();
    t->set_id(in.targets[i].id);
    PutVec(in.targets[i].position, t->mutable_position());
    PutVec(in.targets[i].velocity, t->mutable_velocity());
  }
  out->set_vehicle_count(in.vehicle_count);
  for (std::size_t i = 0; i < std::min<std::size_t>(in.vehicle_count, in.vehicles.size()); ++i) {
    auto* v = out->add_vehicles();
    v->set_vehicle(in.vehicles[i].vehicle);
    PutVec(in.vehicles[i].position, v->mutable_position());
    PutVec(in.vehicles[i].velocity, v->mutable_velocity());
    v->set_yaw_rad(in.vehicles[i].yaw_rad);
  }
}
void ToProto(const SetpointPacket& in, wire::Setpoint* out) {
  out->set_vehicle(in.vehicle);
  recording::ToProto(in.header, out->mutable_header());
  out->set_step(in.step);
  PutVec(in.position, out->mutable_position());
  PutVec(in.velocity, out->mutable_velocity());
  out->set_yaw_rad(in.yaw_rad);
  out->set_yaw_rate_rad_s(in.yaw_rate_rad_s);
  PutVec(in.look_at, out->mutable_look_at());
}
void ToProto(const ClockTickPacket& in, wire::ClockTick* out) {
  recording::ToProto(in.header, out->mutable_header());
  out->set_step(in.step);
  out->set_sim_time_ns(in.sim_time_ns);
  out->set_step_period_ns(in.step_period_ns);
  out->set_realtime(in.realtime);
  out->set_stop(in.stop);
}
void ToProto(const StepDonePacket& in, wire::StepDone* out) {
  out->set_vehicle(in.vehicle);
  out->set_process(static_cast<std::uint32_t>(in.process));
  recording::ToProto(in.header, out->mutable_header());
  out->set_step(in.step);
  out->set_compute_ns(in.compute_ns);
}
void ToProto(const HeartbeatPacket& in, wire::Heartbeat* out) {
  out->set_vehicle(in.vehicle);
  out->set_process(static_cast<std::uint32_t>(in.process));
  recording::ToProto(in.header, out->mutable_header());
  out->set_state(static_cast<std::uint32_t>(in.state));
  out->set_uptime_ns(in.uptime_ns);
  out->set_last_step(in.last_step);
  out->set_messages_sent(in.messages_sent);
  out->set_messages_received(in.messages_received);
  out->set_messages_rejected(in.messages_rejected);
  out->set_messages_dropped(in.messages_dropped);
}

namespace {

// Each message's decoding keeps the reason string its field helpers share; FromProto makes it the
// Error.
bool Decode(const wire::GroundTruth& in, GroundTruthPacket* out, std::string* why) {
  if (!in.has_header()) return (*why = "no header", false);
  out->header = recording::FromProto(in.header());
  out->step = in.step();
  out->sim_time_s = in.sim_time_s();
  if (!Narrow(in.target_count(), "target_count", &out->target_count, why) ||
      !Narrow(in.vehicle_count(), "vehicle_count", &out->vehicle_count, why))
    return false;
  if (static_cast<std::size_t>(in.targets_size()) != out->target_count || out->target_count > out->targets.size()) {
    *why = "targets: " + std::to_string(in.targets_size()) + " entries for target_count " +
           std::to_string(out->target_count) + " (at most " + std::to_string(out->targets.size()) + ")";
    return false;
  }
  if (static_cast<std::size_t>(in.vehicles_size()) != out->vehicle_count || out->vehicle_count > out->vehicles.size()) {
    *why = "vehicles: " + std::to_string(in.vehicles_size()) + " entries for vehicle_count " +
           std::to_string(out->vehicle_count) + " (at most " + std::to_string(out->vehicles.size()) + ")";
    return false;
  }
  for (int i = 0; i < in.targets_size(); ++i) {
    auto& t = out->targets[static_cast<std::size_t>(i)];
    t.id = in.targets(i).id();
    if (!recording::GetFixed(in.targets(i).position(), "targets.position", &t.position, why) ||
        !recording::GetFixed(in.targets(i).velocity(), "targets.velocity", &t.velocity, why))
      return false;
  }
  for (int i = 0; i < in.vehicles_size(); ++i) {
    auto& v = out->vehicles[static_cast<std::size_t>(i)];
    v.vehicle = in.vehicles(i).vehicle();
    v.yaw_rad = in.vehicles(i).yaw_rad();
    if (!recording::GetFixed(in.vehicles(i).position(), "vehicles.position", &v.position, why) ||
        !recording::GetFixed(in.vehicles(i).velocity(), "vehicles.velocity", &v.velocity, why))
      return false;
  }
  return true;
}
bool Decode(const wire::Setpoint& in, SetpointPacket* out, std::string* why) {
  if (!in.has_header()) return (*why = "no header", false);
  out->header = recording::FromProto(in.header());
  out->vehicle = in.vehicle();
  out->step = in.step();
  out->yaw_rad = in.yaw_rad();
  out->yaw_rate_rad_s = in.yaw_rate_rad_s();
  return recording::GetFixed(in.position(), "position", &out->position, why) &&
         recording::GetFixed(in.velocity(), "velocity", &out->velocity, why) &&
         recording::GetFixed(in.look_at(), "look_at", &out->look_at, why);
}
bool Decode(const wire::ClockTick& in, ClockTickPacket* out, std::string* why) {
  if (!in.has_header()) return (*why = "no header", false);
  out->header = recording::FromProto(in.header());
  out->step = in.step();
  out->sim_time_ns = in.sim_time_ns();
  out->step_period_ns = in.step_period_ns();
  out->realtime = in.realtime();
  out->stop = in.stop();
  return true;
}
bool Decode(const wire::StepDone& in, StepDonePacket* out, std::string* why) {
  if (!in.has_header()) return (*why = "no header", false);
  out->header = recording::FromProto(in.header());
  out->vehicle = in.vehicle();
  out->step = in.step();
  out->compute_ns = in.compute_ns();
  return Process(in.process(), &out->process, why);
}
bool Decode(const wire::Heartbeat& in, HeartbeatPacket* out, std::string* why) {
  if (!in.has_header()) return (*why = "no header", false);
  out->header = recording::FromProto(in.header());
  out->vehicle = in.vehicle();
  std::uint8_t state = 0;
  if (!Process(in.process(), &out->process, why) || !Narrow(in.state(), "state", &state, why)) return false;
  if (state > transport::kMaxProcessState) return (*why = "state: unknown value " + std::to_string(state), false);
  out->state = static_cast<transport::ProcessState>(state);
  out->uptime_ns = in.uptime_ns();
  out->last_step = in.last_step();
  out->messages_sent = in.messages_sent();
  out->messages_received = in.messages_received();
  out->messages_rejected = in.messages_rejected();
  out->messages_dropped = in.messages_dropped();
  return true;
}

}  // namespace

core::Result<GroundTruthPacket> FromProto(const wire::GroundTruth& in) {
  return recording::Decoded<GroundTruthPacket>(in, Decode);
}
core::Result<SetpointPacket> FromProto(const wire::Setpoint& in) {
  return recording::Decoded<SetpointPacket>(in, Decode);
}
core::Result<ClockTickPacket> FromProto(const wire::ClockTick& in) {
  return recording::Decoded<ClockTickPacket>(in, Decode);
}
core::Result<StepDonePacket> FromProto(const wire::StepDone& in) {
  return recording::Decoded<StepDonePacket>(in, Decode);
}
core::Result<HeartbeatPacket> FromProto(const wire::Heartbeat& in) {
  return recording::Decoded<HeartbeatPacket>(in, Decode);
}

}  // namespace swarmtrack::cli
