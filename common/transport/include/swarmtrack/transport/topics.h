#pragma once
/// Topics, their message types and their QoS classes (the table is in common/transport/QOS.md).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

#include "swarmtrack/protocol/packets.h"
#include "swarmtrack/protocol/topic_names.h"
#include "swarmtrack/protocol/videography_packets.h"
#include "swarmtrack/transport/messages.h"

namespace swarmtrack::transport {

using protocol::ConsensusPacket;
using protocol::ObservationPacket;
using protocol::TargetEstimatePacket;
using protocol::VehicleStatePacket;
using protocol::FilmedTargetPacket;
using protocol::PredictedTrajectoryPacket;
using protocol::ShotAssignmentPacket;
using protocol::TargetPredictionPacket;

/// Every message type the transport carries.
enum class MessageKind : std::uint8_t {
  kVehicleState = 0,
  kGroundTruth = 1,
  kObservation = 2,
  kConsensus = 3,
  kTargetEstimate = 4,
  kSetpoint = 5,
  kHeartbeat = 6,
  kClockTick = 7,
  kStepDone = 8,
  kShotAssignment = 9,
  kPredictedTrajectory = 10,
  kFilmedTarget = 11,
  kTargetPrediction = 12,
};
inline constexpr std::size_t kMessageKindCount = 13;
const char* ToString(MessageKind kind);

enum class Reliability : std::uint8_t { kBestEffort, kReliable };
enum class Durability : std::uint8_t { kVolatile, kTransientLocal };
enum class History : std::uint8_t { kKeepLast, kKeepAll };

/// The QoS the transport sets explicitly on both sides (never the vendor defaults, which differ).
struct Qos {
  Reliability reliability = Reliability::kReliable;
  Durability durability = Durability::kVolatile;
  History history = History::kKeepLast;
  std::int32_t depth = 1;  ///< per instance (key), for kKeepLast

  friend bool operator==(const Qos&, const Qos&) = default;
};

/// Classes of topics; QoS per class (see QOS.md for the reasoning).
enum class QosClass : std::uint8_t {
  kState,     ///< latest value per vehicle: best-effort, volatile, keep-last 1 per key
  kExchange,  ///< per-step / per-round data: reliable, volatile, keep-last 32 per key
  kCommand,   ///< commands and configuration: reliable, transient-local, keep-last 1 per key
  kClock,     ///< lockstep tick and acks: reliable, transient-local, keep-last 4 per key
};
Qos QosFor(QosClass qos_class);

/// Compile-time description of a message type: wire kind, default topic name (protocol/topic_names.h),
/// QoS class.
template <typename T>
struct MessageTraits;

#define SWARMTRACK_TRANSPORT_MESSAGE(Type, Kind, Topic, Class)           \
  template <>                                                            \
  struct MessageTraits<Type> {                                           \
    static constexpr MessageKind kKind = MessageKind::Kind;              \
    static constexpr std::string_view kTopic = Topic;                    \
    static constexpr QosClass kQosClass = QosClass::Class;               \
  }

SWARMTRACK_TRANSPORT_MESSAGE(VehicleStatePacket, kVehicleState, protocol::topic::kVehicleState, kState);
SWARMTRACK_TRANSPORT_MESSAGE(GroundTruthPacket, kGroundTruth, protocol::topic::kGroundTruth, kExchange);
SWARMTRACK_TRANSPORT_MESSAGE(ObservationPacket, kObservation, protocol::topic::kObservation, kExchange);
SWARMTRACK_TRANSPORT_MESSAGE(ConsensusPacket, kConsensus, protocol::topic::kConsensus, kExchange);
SWARMTRACK_TRANSPORT_MESSAGE(TargetEstimatePacket, kTargetEstimate, protocol::topic::kTargetEstimate, kExchange);
SWARMTRACK_TRANSPORT_MESSAGE(SetpointPacket, kSetpoint, protocol::topic::kSetpoint, kCommand);
SWARMTRACK_TRANSPORT_MESSAGE(HeartbeatPacket, kHeartbeat, protocol::topic::kHeartbeat, kState);
SWARMTRACK_TRANSPORT_MESSAGE(ClockTickPacket, kClockTick, protocol::topic::kClock, kClock);
SWARMTRACK_TRANSPORT_MESSAGE(StepDonePacket, kStepDone, protocol::topic::kStepDone, kClock);
// Videography drones (services/videography_*): the services set the QoS they need per endpoint.
SWARMTRACK_TRANSPORT_MESSAGE(ShotAssignmentPacket, kShotAssignment, protocol::topic::kVideographyAssignment, kCommand);
SWARMTRACK_TRANSPORT_MESSAGE(PredictedTrajectoryPacket, kPredictedTrajectory, protocol::topic::kVideographyTrajectory,
                             kExchange);
SWARMTRACK_TRANSPORT_MESSAGE(FilmedTargetPacket, kFilmedTarget, protocol::topic::kVideographyTarget, kExchange);
SWARMTRACK_TRANSPORT_MESSAGE(TargetPredictionPacket, kTargetPrediction, protocol::topic::kVideographyTargetPrediction,
                             kExchange);

#undef SWARMTRACK_TRANSPORT_MESSAGE

/// The DDS instance key of a sample (what `@key` selects in the IDL), as one integer; 0 for
/// unkeyed topics. The in-process transport uses it for keep-last-per-key.
std::uint64_t InstanceKey(const VehicleStatePacket& m);
std::uint64_t InstanceKey(const GroundTruthPacket& m);
std::uint64_t InstanceKey(const ObservationPacket& m);
std::uint64_t InstanceKey(const ConsensusPacket& m);
std::uint64_t InstanceKey(const TargetEstimatePacket& m);
std::uint64_t InstanceKey(const SetpointPacket& m);
std::uint64_t InstanceKey(const HeartbeatPacket& m);
std::uint64_t InstanceKey(const ClockTickPacket& m);
std::uint64_t InstanceKey(const StepDonePacket& m);
std::uint64_t InstanceKey(const ShotAssignmentPacket& m);
std::uint64_t InstanceKey(const PredictedTrajectoryPacket& m);
std::uint64_t InstanceKey(const FilmedTargetPacket& m);
std::uint64_t InstanceKey(const TargetPredictionPacket& m);

/// The sender's position a message carries (for radio-range emulation), if it carries one:
/// ConsensusPacket::sender_position, VehicleStatePacket::position, else nullopt.
inline std::optional<Vec3> SenderPosition(const ConsensusPacket& m) { return m.sender_position; }
inline std::optional<Vec3> SenderPosition(const VehicleStatePacket& m) { return m.position; }
template <typename T>
std::optional<Vec3> SenderPosition(const T& /*m*/) {
  return std::nullopt;
}

}  // namespace swarmtrack::transport
