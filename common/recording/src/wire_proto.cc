#include "swarmtrack/recording/wire_proto.h"

#include <cmath>
#include <limits>

namespace swarmtrack::recording {
namespace {

template <typename Vec, typename Repeated>
void Put(const Vec& v, Repeated* out) {
  out->Clear();
  for (Eigen::Index i = 0; i < v.size(); ++i) out->Add(v(i));
}

}  // namespace

void ToProto(const protocol::Header& in, wire::MessageHeader* out) {
  out->set_sender(in.sender);
  out->set_sequence(in.sequence);
  out->set_stamp_ns(in.stamp_ns);
}

void ToProto(const protocol::VehicleStatePacket& in, wire::VehicleState* out) {
  out->set_vehicle(in.header.sender);
  ToProto(in.header, out->mutable_header());
  out->set_step(in.step);
  Put(in.position, out->mutable_position());
  Put(in.velocity, out->mutable_velocity());
  out->set_yaw_rad(in.yaw_rad);
  out->set_mode(static_cast<std::uint32_t>(in.mode));
  out->set_has_centre(in.has_centre);
  Put(in.orbit_centre, out->mutable_orbit_centre());
}

void ToProto(const protocol::ConsensusPacket& in, wire::Consensus* out) {
  out->set_vehicle(in.header.sender);
  ToProto(in.header, out->mutable_header());
  out->set_step(in.step);
  out->set_exchange(static_cast<std::uint32_t>(in.exchange));
  out->set_round(in.round);
  Put(in.sender_position, out->mutable_sender_position());
  out->set_degree(in.degree);
  out->mutable_mass()->Clear();
  const std::size_t n = std::min<std::size_t>(in.mass_size, in.mass.size());
  for (std::size_t i = 0; i < n; ++i) out->add_mass(in.mass[i]);
  out->set_send_mono_ns(in.send_mono_ns);
}

void ToProto(const protocol::ObservationPacket& in, wire::Observation* out) {
  out->set_vehicle(in.header.sender);
  ToProto(in.header, out->mutable_header());
  out->set_step(in.step);
  out->set_target_visible(in.target_visible);
  out->set_bearing_rad(in.bearing_rad);
  out->set_yaw_rad(in.yaw_rad);
  Put(in.gps_position, out->mutable_gps_position());
  // Unset when NaN (no gimbal): the same as a recording from before the fields existed.
  if (!std::isnan(in.gimbal_yaw_rad)) out->set_gimbal_yaw_rad(in.gimbal_yaw_rad);
  if (!std::isnan(in.gimbal_roll_rad)) out->set_gimbal_roll_rad(in.gimbal_roll_rad);
  if (!std::isnan(in.gimbal_pitch_rad)) out->set_gimbal_pitch_rad(in.gimbal_pitch_rad);
}

void ToProto(const protocol::TargetEstimatePacket& in, wire::TargetEstimate* out) {
  out->set_vehicle(in.header.sender);
  out->set_target(in.target);
  ToProto(in.header, out->mutable_header());
  out->set_step(in.step);
  out->set_valid(in.valid);
  out->set_stage(static_cast<std::uint32_t>(in.stage));
  Put(in.position, out->mutable_position());
  Put(in.velocity, out->mutable_velocity());
  out->mutable_covariance()->Clear();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) out->add_covariance(in.covariance(r, c));
  }
}

namespace {
template <typename T>
bool Narrow(std::uint64_t v, const char* field, T* out, std::string* why) {
  if (v > std::numeric_limits<T>::max()) {
    *why = std::string(field) + ": " + std::to_string(v) + " is beyond its wire type";
    return false;
  }
  *out = static_cast<T>(v);
  return true;
}
bool SameVehicle(std::uint32_t vehicle, const protocol::Header& h, std::string* why) {
  if (vehicle == h.sender) return true;
  *why = "vehicle " + std::to_string(vehicle) + " differs from header.sender " + std::to_string(h.sender);
  return false;
}
}  // namespace

protocol::Header FromProto(const wire::MessageHeader& in) {
  protocol::Header out;
  out.sender = in.sender();
  out.sequence = in.sequence();
  out.stamp_ns = in.stamp_ns();
  return out;
}

namespace {

// Each message's decoding keeps the reason string its field helpers (GetFixed, Narrow) share;
// FromProto makes it the Error.
bool Decode(const wire::VehicleState& in, protocol::VehicleStatePacket* out, std::string* why) {
  if (!in.has_header()) return (*why = "no header", false);
  out->header = FromProto(in.header());
  out->step = in.step();
  out->yaw_rad = in.yaw_rad();
  out->has_centre = in.has_centre();
  std::uint8_t mode = 0;
  if (!SameVehicle(in.vehicle(), out->header, why) || !GetFixed(in.position(), "position", &out->position, why) ||
      !GetFixed(in.velocity(), "velocity", &out->velocity, why) ||
      !GetFixed(in.orbit_centre(), "orbit_centre", &out->orbit_centre, why) || !Narrow(in.mode(), "mode", &mode, why))
    return false;
  out->mode = static_cast<protocol::FlightMode>(mode);
  return true;
}

bool Decode(const wire::Consensus& in, protocol::ConsensusPacket* out, std::string* why) {
  if (!in.has_header()) return (*why = "no header", false);
  out->header = FromProto(in.header());
  out->step = in.step();
  std::uint8_t exchange = 0;
  if (!SameVehicle(in.vehicle(), out->header, why) || !Narrow(in.exchange(), "exchange", &exchange, why) ||
      !Narrow(in.round(), "round", &out->round, why) || !Narrow(in.degree(), "degree", &out->degree, why) ||
      !GetFixed(in.sender_position(), "sender_position", &out->sender_position, why))
    return false;
  out->exchange = static_cast<protocol::Exchange>(exchange);
  if (static_cast<std::size_t>(in.mass_size()) > out->mass.size()) {
    *why = "mass: " + std::to_string(in.mass_size()) + " values, at most " + std::to_string(out->mass.size());
    return false;
  }
  out->mass_size = static_cast<std::uint8_t>(in.mass_size());
  out->mass.fill(0.0);
  for (int i = 0; i < in.mass_size(); ++i) out->mass[static_cast<std::size_t>(i)] = in.mass(i);
  out->send_mono_ns = in.send_mono_ns();
  return true;
}

bool Decode(const wire::Observation& in, protocol::ObservationPacket* out, std::string* why) {
  if (!in.has_header()) return (*why = "no header", false);
  out->header = FromProto(in.header());
  out->step = in.step();
  out->target_visible = in.target_visible();
  out->bearing_rad = in.bearing_rad();
  out->yaw_rad = in.yaw_rad();
  out->gimbal_yaw_rad = in.has_gimbal_yaw_rad() ? in.gimbal_yaw_rad() : kNaN;
  out->gimbal_roll_rad = in.has_gimbal_roll_rad() ? in.gimbal_roll_rad() : kNaN;
  out->gimbal_pitch_rad = in.has_gimbal_pitch_rad() ? in.gimbal_pitch_rad() : kNaN;
  return SameVehicle(in.vehicle(), out->header, why) &&
         GetFixed(in.gps_position(), "gps_position", &out->gps_position, why);
}

bool Decode(const wire::TargetEstimate& in, protocol::TargetEstimatePacket* out, std::string* why) {
  if (!in.has_header()) return (*why = "no header", false);
  out->header = FromProto(in.header());
  out->target = in.target();
  out->step = in.step();
  out->valid = in.valid();
  std::uint8_t stage = 0;
  if (!SameVehicle(in.vehicle(), out->header, why) || !Narrow(in.stage(), "stage", &stage, why) ||
      !GetFixed(in.position(), "position", &out->position, why) ||
      !GetFixed(in.velocity(), "velocity", &out->velocity, why))
    return false;
  out->stage = static_cast<protocol::FlightMode>(stage);
  if (in.covariance_size() != 16) {
    *why = "covariance: " + std::to_string(in.covariance_size()) + " values, expected 16";
    return false;
  }
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) out->covariance(r, c) = in.covariance(r * 4 + c);
  }
  return true;
}

}  // namespace

core::Result<protocol::VehicleStatePacket> FromProto(const wire::VehicleState& in) {
  return Decoded<protocol::VehicleStatePacket>(in, Decode);
}
core::Result<protocol::ConsensusPacket> FromProto(const wire::Consensus& in) {
  return Decoded<protocol::ConsensusPacket>(in, Decode);
}
core::Result<protocol::ObservationPacket> FromProto(const wire::Observation& in) {
  return Decoded<protocol::ObservationPacket>(in, Decode);
}
core::Result<protocol::TargetEstimatePacket> FromProto(const wire::TargetEstimate& in) {
  return Decoded<protocol::TargetEstimatePacket>(in, Decode);
}

}  // namespace swarmtrack::recording
