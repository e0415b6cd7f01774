#include "swarmtrack/recording/wire_proto.h"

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

}  // namespace swarmtrack::recording
