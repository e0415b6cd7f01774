#pragma once
// Neutral <-> Cyclone DDS generated C types (internal to the transport and its tests).

#include <string>

#include <swarmtrack/msg/Estimation.h>
#include <swarmtrack/msg/System.h>
#include <swarmtrack/msg/Vehicle.h>
#include <swarmtrack/msg/Videography.h>

#include "swarmtrack/transport/messages.h"
#include "swarmtrack/transport/topics.h"

namespace swarmtrack::transport::cyclone {
#define ST_T(Name) ::swarmtrack_msg_##Name
#include "../convert_decl.inc"
#undef ST_T

/// The Cyclone generated type and its topic descriptor for each neutral type.
template <typename T>
struct Wire;
#define SWARMTRACK_CYCLONE_WIRE(Neutral, Name)                                   \
  template <>                                                                    \
  struct Wire<Neutral> {                                                         \
    using Type = ::swarmtrack_msg_##Name;                                        \
    static const dds_topic_descriptor_t* Descriptor() { return &::swarmtrack_msg_##Name##_desc; } \
  }
SWARMTRACK_CYCLONE_WIRE(VehicleStatePacket, VehicleState);
SWARMTRACK_CYCLONE_WIRE(GroundTruthPacket, GroundTruth);
SWARMTRACK_CYCLONE_WIRE(ObservationPacket, Observation);
SWARMTRACK_CYCLONE_WIRE(ConsensusPacket, Consensus);
SWARMTRACK_CYCLONE_WIRE(TargetEstimatePacket, TargetEstimate);
SWARMTRACK_CYCLONE_WIRE(SetpointPacket, Setpoint);
SWARMTRACK_CYCLONE_WIRE(HeartbeatPacket, Heartbeat);
SWARMTRACK_CYCLONE_WIRE(ClockTickPacket, ClockTick);
SWARMTRACK_CYCLONE_WIRE(StepDonePacket, StepDone);
SWARMTRACK_CYCLONE_WIRE(ShotAssignmentPacket, ShotAssignment);
SWARMTRACK_CYCLONE_WIRE(PredictedTrajectoryPacket, PredictedTrajectory);
SWARMTRACK_CYCLONE_WIRE(FilmedTargetPacket, FilmedTarget);
SWARMTRACK_CYCLONE_WIRE(TargetPredictionPacket, TargetPrediction);
#undef SWARMTRACK_CYCLONE_WIRE

}  // namespace swarmtrack::transport::cyclone
