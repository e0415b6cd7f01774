#pragma once
// Internal: backend factories and a MessageKind -> type dispatcher.

#include <memory>
#include <utility>

#include "swarmtrack/transport/backend.h"
#include "swarmtrack/transport/transport.h"

namespace swarmtrack::transport::detail {

Result<std::unique_ptr<ParticipantBackend>> MakeInProcessBackend(const TransportOptions& options);
#ifdef SWARMTRACK_TRANSPORT_HAS_FASTDDS
Result<std::unique_ptr<ParticipantBackend>> MakeFastDdsBackend(const TransportOptions& options);
Result<std::unique_ptr<DiscoveryServer>> MakeFastDdsDiscoveryServer(const TransportOptions& options);
#endif
#ifdef SWARMTRACK_TRANSPORT_HAS_CYCLONEDDS
Result<std::unique_ptr<ParticipantBackend>> MakeCycloneBackend(const TransportOptions& options);
#endif

template <typename T>
struct Tag {
  using type = T;
};

/// Calls fn(Tag<T>{}) for the T that `kind` names.
template <typename Fn>
auto VisitKind(MessageKind kind, Fn&& fn) {
  switch (kind) {
    case MessageKind::kVehicleState: return fn(Tag<VehicleStatePacket>{});
    case MessageKind::kGroundTruth: return fn(Tag<GroundTruthPacket>{});
    case MessageKind::kObservation: return fn(Tag<ObservationPacket>{});
    case MessageKind::kConsensus: return fn(Tag<ConsensusPacket>{});
    case MessageKind::kTargetEstimate: return fn(Tag<TargetEstimatePacket>{});
    case MessageKind::kSetpoint: return fn(Tag<SetpointPacket>{});
    case MessageKind::kHeartbeat: return fn(Tag<HeartbeatPacket>{});
    case MessageKind::kClockTick: return fn(Tag<ClockTickPacket>{});
    case MessageKind::kShotAssignment: return fn(Tag<ShotAssignmentPacket>{});
    case MessageKind::kPredictedTrajectory: return fn(Tag<PredictedTrajectoryPacket>{});
    case MessageKind::kFilmedTarget: return fn(Tag<FilmedTargetPacket>{});
    case MessageKind::kTargetPrediction: return fn(Tag<TargetPredictionPacket>{});
    case MessageKind::kStepDone: break;
  }
  return fn(Tag<StepDonePacket>{});
}

/// Clamp a timeout to something the vendors accept (no negatives, at most a day).
inline std::chrono::nanoseconds ClampTimeout(std::chrono::nanoseconds t) {
  if (t < std::chrono::nanoseconds::zero()) return std::chrono::nanoseconds::zero();
  constexpr auto kDay = std::chrono::hours(24);
  return t > kDay ? std::chrono::nanoseconds(kDay) : t;
}

}  // namespace swarmtrack::transport::detail
