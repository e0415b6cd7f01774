#pragma once
/// The videography wire packets (protocol/videography_packets.h) as their Protobuf mirrors
/// (proto/swarmtrack/msg/Videography.proto), field for field; fixed arrays keep only their used
/// entries (entry_count, reference_count, point_count). FromProto is the way back (the report of a
/// recording): the packet, or an error (ErrorCode::kUndecodable) naming the field when the message
/// cannot be one (too many entries, a point that is not 3 values, a value beyond its wire type);
/// the values themselves are judged by protocol::IsValid.

#include <string>

#include "swarmtrack/core/result.h"
#include "swarmtrack/msg/Videography.pb.h"
#include "swarmtrack/protocol/videography_packets.h"
#include "swarmtrack/recording/error.h"

namespace swarmtrack::recording {

void ToProto(const protocol::ShotAssignmentPacket& in, wire::ShotAssignment* out);
void ToProto(const protocol::PredictedTrajectoryPacket& in, wire::PredictedTrajectory* out);
void ToProto(const protocol::FilmedTargetPacket& in, wire::FilmedTarget* out);
void ToProto(const protocol::TargetPredictionPacket& in, wire::TargetPrediction* out);

core::Result<protocol::ShotAssignmentPacket> FromProto(const wire::ShotAssignment& in);
core::Result<protocol::PredictedTrajectoryPacket> FromProto(const wire::PredictedTrajectory& in);
core::Result<protocol::FilmedTargetPacket> FromProto(const wire::FilmedTarget& in);
core::Result<protocol::TargetPredictionPacket> FromProto(const wire::TargetPrediction& in);

}  // namespace swarmtrack::recording
