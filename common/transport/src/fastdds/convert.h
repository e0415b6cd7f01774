#pragma once
// Neutral <-> Fast DDS generated types (internal to the transport and its tests).

#include <string>

#include <swarmtrack/msg/EstimationPubSubTypes.h>
#include <swarmtrack/msg/SystemPubSubTypes.h>
#include <swarmtrack/msg/VehiclePubSubTypes.h>
#include <swarmtrack/msg/VideographyPubSubTypes.h>

#include "swarmtrack/transport/messages.h"
#include "swarmtrack/transport/topics.h"

namespace swarmtrack::transport::fastdds {
#define ST_T(Name) ::swarmtrack::msg::Name
#include "../convert_decl.inc"
#undef ST_T

/// The Fast DDS generated type and its TopicDataType for each neutral type.
template <typename T>
struct Wire;
template <> struct Wire<VehicleStatePacket> { using Type = ::swarmtrack::msg::VehicleState; using PubSub = ::swarmtrack::msg::VehicleStatePubSubType; };
template <> struct Wire<GroundTruthPacket> { using Type = ::swarmtrack::msg::GroundTruth; using PubSub = ::swarmtrack::msg::GroundTruthPubSubType; };
template <> struct Wire<ObservationPacket> { using Type = ::swarmtrack::msg::Observation; using PubSub = ::swarmtrack::msg::ObservationPubSubType; };
template <> struct Wire<ConsensusPacket> { using Type = ::swarmtrack::msg::Consensus; using PubSub = ::swarmtrack::msg::ConsensusPubSubType; };
template <> struct Wire<TargetEstimatePacket> { using Type = ::swarmtrack::msg::TargetEstimate; using PubSub = ::swarmtrack::msg::TargetEstimatePubSubType; };
template <> struct Wire<SetpointPacket> { using Type = ::swarmtrack::msg::Setpoint; using PubSub = ::swarmtrack::msg::SetpointPubSubType; };
template <> struct Wire<HeartbeatPacket> { using Type = ::swarmtrack::msg::Heartbeat; using PubSub = ::swarmtrack::msg::HeartbeatPubSubType; };
template <> struct Wire<ClockTickPacket> { using Type = ::swarmtrack::msg::ClockTick; using PubSub = ::swarmtrack::msg::ClockTickPubSubType; };
template <> struct Wire<StepDonePacket> { using Type = ::swarmtrack::msg::StepDone; using PubSub = ::swarmtrack::msg::StepDonePubSubType; };
template <> struct Wire<ShotAssignmentPacket> { using Type = ::swarmtrack::msg::ShotAssignment; using PubSub = ::swarmtrack::msg::ShotAssignmentPubSubType; };
template <> struct Wire<PredictedTrajectoryPacket> { using Type = ::swarmtrack::msg::PredictedTrajectory; using PubSub = ::swarmtrack::msg::PredictedTrajectoryPubSubType; };
template <> struct Wire<FilmedTargetPacket> { using Type = ::swarmtrack::msg::FilmedTarget; using PubSub = ::swarmtrack::msg::FilmedTargetPubSubType; };
template <> struct Wire<TargetPredictionPacket> { using Type = ::swarmtrack::msg::TargetPrediction; using PubSub = ::swarmtrack::msg::TargetPredictionPubSubType; };

}  // namespace swarmtrack::transport::fastdds
