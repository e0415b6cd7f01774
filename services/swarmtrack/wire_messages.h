#pragma once
/// The transport's own messages (transport/messages.h: ground truth, setpoint, clock tick, step
/// acknowledgement, heartbeat) as their Protobuf mirrors (proto/swarmtrack/msg) and back, shared by
/// `swarmtrack record` (wire -> file) and `swarmtrack replay` (file -> wire). The protocol packets'
/// conversions are recording/wire_proto.h. FromProto returns the packet or an error
/// (recording::ErrorCode::kUndecodable) naming the field when a message cannot be the packet (a
/// vector of the wrong length, too many entries, a value beyond its wire type); it does not judge
/// the values.

#include <string>

#include "swarmtrack/msg/Estimation.pb.h"
#include "swarmtrack/msg/System.pb.h"
#include "swarmtrack/msg/Vehicle.pb.h"
#include "swarmtrack/recording/wire_proto.h"
#include "swarmtrack/transport/transport.h"

namespace swarmtrack::cli {

void ToProto(const transport::GroundTruthPacket& in, wire::GroundTruth* out);
void ToProto(const transport::SetpointPacket& in, wire::Setpoint* out);
void ToProto(const transport::ClockTickPacket& in, wire::ClockTick* out);
void ToProto(const transport::StepDonePacket& in, wire::StepDone* out);
void ToProto(const transport::HeartbeatPacket& in, wire::Heartbeat* out);

core::Result<transport::GroundTruthPacket> FromProto(const wire::GroundTruth& in);
core::Result<transport::SetpointPacket> FromProto(const wire::Setpoint& in);
core::Result<transport::ClockTickPacket> FromProto(const wire::ClockTick& in);
core::Result<transport::StepDonePacket> FromProto(const wire::StepDone& in);
core::Result<transport::HeartbeatPacket> FromProto(const wire::Heartbeat& in);

/// The Protobuf mirror of each wire type.
template <typename T>
struct ProtoOf;
template <>
struct ProtoOf<protocol::VehicleStatePacket> {
  using Type = wire::VehicleState;
};
template <>
struct ProtoOf<protocol::ObservationPacket> {
  using Type = wire::Observation;
};
template <>
struct ProtoOf<protocol::ConsensusPacket> {
  using Type = wire::Consensus;
};
template <>
struct ProtoOf<protocol::TargetEstimatePacket> {
  using Type = wire::TargetEstimate;
};
template <>
struct ProtoOf<transport::GroundTruthPacket> {
  using Type = wire::GroundTruth;
};
template <>
struct ProtoOf<transport::SetpointPacket> {
  using Type = wire::Setpoint;
};
template <>
struct ProtoOf<transport::ClockTickPacket> {
  using Type = wire::ClockTick;
};
template <>
struct ProtoOf<transport::StepDonePacket> {
  using Type = wire::StepDone;
};
template <>
struct ProtoOf<transport::HeartbeatPacket> {
  using Type = wire::Heartbeat;
};

/// Any wire type to its mirror (protocol packets through recording/wire_proto.h).
template <typename T>
void AnyToProto(const T& in, typename ProtoOf<T>::Type* out) {
  if constexpr (requires { recording::ToProto(in, out); }) {
    recording::ToProto(in, out);
  } else {
    ToProto(in, out);
  }
}
template <typename T>
core::Result<T> AnyFromProto(const typename ProtoOf<T>::Type& in) {
  if constexpr (requires { recording::FromProto(in); }) {
    return recording::FromProto(in);
  } else {
    return FromProto(in);
  }
}

}  // namespace swarmtrack::cli
