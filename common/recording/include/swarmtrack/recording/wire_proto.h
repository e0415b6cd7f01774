#pragma once
/// Wire packets (swarmtrack::protocol) as their Protobuf mirrors (proto/swarmtrack/msg), field
/// for field; variable-length arrays keep only their used entries. FromProto is the way back (a
/// recording replayed on DDS): false with `why` naming the field when the message cannot be a
/// packet (a vector of the wrong length, a value beyond its wire type); it does not judge the
/// values (protocol::IsValid does).

#include <string>

#include "swarmtrack/msg/Estimation.pb.h"
#include "swarmtrack/msg/Header.pb.h"
#include "swarmtrack/msg/System.pb.h"
#include "swarmtrack/msg/Vehicle.pb.h"
#include "swarmtrack/protocol/packets.h"

namespace swarmtrack::recording {

void ToProto(const protocol::Header& in, wire::MessageHeader* out);
void ToProto(const protocol::VehicleStatePacket& in, wire::VehicleState* out);
void ToProto(const protocol::ConsensusPacket& in, wire::Consensus* out);
void ToProto(const protocol::ObservationPacket& in, wire::Observation* out);
void ToProto(const protocol::TargetEstimatePacket& in, wire::TargetEstimate* out);

bool FromProto(const wire::MessageHeader& in, protocol::Header* out, std::string* why);
bool FromProto(const wire::VehicleState& in, protocol::VehicleStatePacket* out, std::string* why);
bool FromProto(const wire::Consensus& in, protocol::ConsensusPacket* out, std::string* why);
bool FromProto(const wire::Observation& in, protocol::ObservationPacket* out, std::string* why);
bool FromProto(const wire::TargetEstimate& in, protocol::TargetEstimatePacket* out, std::string* why);

/// A repeated double field of exactly `n` entries into `out` (Eigen vector of size n); false with
/// `why` naming `field` otherwise. Shared by the FromProto of other wire messages.
template <typename Repeated, typename Vec>
bool GetFixed(const Repeated& in, const char* field, Vec* out, std::string* why) {
  if (in.size() != out->size()) {
    *why = std::string(field) + ": " + std::to_string(in.size()) + " values, expected " + std::to_string(out->size());
    return false;
  }
  for (int i = 0; i < in.size(); ++i) (*out)(i) = in.Get(i);
  return true;
}

}  // namespace swarmtrack::recording
