#pragma once
/// Wire packets (swarmtrack::protocol) as their Protobuf mirrors (proto/swarmtrack/msg), field
/// for field; variable-length arrays keep only their used entries.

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

}  // namespace swarmtrack::recording
