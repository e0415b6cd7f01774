#pragma once
/// Wire packets (swarmtrack::protocol) as their Protobuf mirrors (proto/swarmtrack/msg), field
/// for field; variable-length arrays keep only their used entries. FromProto is the way back (a
/// recording replayed on DDS): the packet, or an error (ErrorCode::kUndecodable) naming the field
/// when the message cannot be one (a vector of the wrong length, a value beyond its wire type); it
/// does not judge the values (protocol::IsValid does).

#include <string>

#include "swarmtrack/core/result.h"
#include "swarmtrack/msg/Estimation.pb.h"
#include "swarmtrack/msg/Header.pb.h"
#include "swarmtrack/msg/System.pb.h"
#include "swarmtrack/msg/Vehicle.pb.h"
#include "swarmtrack/protocol/packets.h"
#include "swarmtrack/recording/error.h"

namespace swarmtrack::recording {

void ToProto(const protocol::Header& in, wire::MessageHeader* out);
void ToProto(const protocol::VehicleStatePacket& in, wire::VehicleState* out);
void ToProto(const protocol::ConsensusPacket& in, wire::Consensus* out);
void ToProto(const protocol::ObservationPacket& in, wire::Observation* out);
void ToProto(const protocol::TargetEstimatePacket& in, wire::TargetEstimate* out);

/// Every header is one (no field can be out of range).
protocol::Header FromProto(const wire::MessageHeader& in);
core::Result<protocol::VehicleStatePacket> FromProto(const wire::VehicleState& in);
core::Result<protocol::ConsensusPacket> FromProto(const wire::Consensus& in);
core::Result<protocol::ObservationPacket> FromProto(const wire::Observation& in);
core::Result<protocol::TargetEstimatePacket> FromProto(const wire::TargetEstimate& in);

/// A repeated double field of exactly `n` entries into `out` (Eigen vector of size n); false with
/// `why` naming `field` otherwise. A building block of the FromProto implementations (here, the
/// videography messages' and the CLI's), which turn its reason into their Error.
template <typename Repeated, typename Vec>
bool GetFixed(const Repeated& in, const char* field, Vec* out, std::string* why) {
  if (in.size() != out->size()) {
    *why = std::string(field) + ": " + std::to_string(in.size()) + " values, expected " + std::to_string(out->size());
    return false;
  }
  for (int i = 0; i < in.size(); ++i) (*out)(i) = in.Get(i);
  return true;
}

/// `in` decoded into a Packet by `decode` (a file's field-for-field decoder, false with the reason
/// in `why`), or that reason as ErrorCode::kUndecodable. The last step of every FromProto here, the
/// videography messages' and the CLI's; Packet is named, `decode` may be an overload set.
template <typename Packet, typename Message>
core::Result<Packet> Decoded(const Message& in, bool (*decode)(const Message&, Packet*, std::string*)) {
  auto p = Packet();
  std::string why;
  if (!decode(in, &p, &why)) return MakeError(ErrorCode::kUndecodable, why);
  return p;
}

}  // namespace swarmtrack::recording
