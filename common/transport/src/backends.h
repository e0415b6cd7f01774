#pragma once
// Internal: backend factories and a MessageKind -> type dispatcher.

#include <memory>
#include <utility>
#include <vector>

#include "swarmtrack/transport/backend.h"
#include "swarmtrack/transport/transport.h"

namespace swarmtrack::transport::detail {

/// One vendor's entry in the registry of backends. Each backend folder (src/inprocess,
/// src/fastdds, src/cyclone) defines its entry in its registration.cc and is listed once in
/// common/transport/CMakeLists.txt; MakeTransport, MakeDiscoveryServer and CapabilitiesOf know the
/// vendors only through this table.
struct BackendInfo {
  Vendor vendor = Vendor::kInProcess;
  /// Creates one participant (never nullptr).
  Result<std::unique_ptr<ParticipantBackend>> (*make_participant)(const TransportOptions& options) = nullptr;
  /// Starts a discovery server for Discovery::kServer clients; nullptr: the vendor has no
  /// discovery-server client, and MakeTransport refuses Discovery::kServer for it.
  Result<std::unique_ptr<DiscoveryServer>> (*make_discovery_server)(const TransportOptions& options) = nullptr;
  /// DDS Security plugins (TransportOptions::security).
  bool security = false;
};

/// The backends compiled into this build, in the order CMake lists them (generated list).
const std::vector<BackendInfo>& Backends();
/// The entry of `vendor`, nullptr when it is not compiled in.
const BackendInfo* FindBackend(Vendor vendor);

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
