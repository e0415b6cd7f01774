#pragma once
/// The videography wire packets (protocol/videography_packets.h) as their Protobuf mirrors
/// (proto/swarmtrack/msg/Videography.proto), field for field; fixed arrays keep only their used
/// entries (entry_count, reference_count, point_count). FromProto is the way back (the report of a
/// recording): false with `why` naming the field when the message cannot be the packet (too many
/// entries, a point that is not 3 values, a value beyond its wire type); the values themselves
/// are judged by protocol::IsValid.

#include <string>

#include "swarmtrack/msg/Videography.pb.h"
#include "swarmtrack/protocol/videography_packets.h"

namespace swarmtrack::recording {

void ToProto(const protocol::ShotAssignmentPacket& in, wire::ShotAssignment* out);
void ToProto(const protocol::PredictedTrajectoryPacket& in, wire::PredictedTrajectory* out);
void ToProto(const protocol::FilmedTargetPacket& in, wire::FilmedTarget* out);
void ToProto(const protocol::TargetPredictionPacket& in, wire::TargetPrediction* out);

bool FromProto(const wire::ShotAssignment& in, protocol::ShotAssignmentPacket* out, std::string* why);
bool FromProto(const wire::PredictedTrajectory& in, protocol::PredictedTrajectoryPacket* out, std::string* why);
bool FromProto(const wire::FilmedTarget& in, protocol::FilmedTargetPacket* out, std::string* why);
bool FromProto(const wire::TargetPrediction& in, protocol::TargetPredictionPacket* out, std::string* why);

}  // namespace swarmtrack::recording
