#pragma once
/// Every DDS topic name of swarmtrack, in one place: the services, the transport's default topic per
/// message type (transport/topics.h MessageTraits), the recorder and replay, and the DDS Security
/// permissions (`swarmtrack security init` asks `swarmtrack security topics`, which prints
/// PublishGrants) all take their names from here. On the wire each name is preceded by the run's
/// topic prefix (EndpointOptions / --prefix; empty by default). A recording's channel of a topic is
/// Channel(topic) = "/" + topic (the MCAP / Foxglove convention).
///
/// Header-only and free of DDS: common/protocol sits below the transport, the recorder and the
/// chameleon library, which all use it.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace swarmtrack::protocol::topic {

/// Every topic name starts with this.
inline constexpr std::string_view kRoot = "swarmtrack/";

// --- bearing-only swarm (services/world, sensing, estimator, control) ---
inline constexpr std::string_view kVehicleState = "swarmtrack/vehicle_state";  ///< broadcast, key sender
inline constexpr std::string_view kGroundTruth = "swarmtrack/ground_truth";    ///< world only, unkeyed
/// Observations, also per vehicle: PerVehicle(kObservation, v) (sensing -> its estimator).
inline constexpr std::string_view kObservation = "swarmtrack/observation";
inline constexpr std::string_view kConsensus = "swarmtrack/consensus";
/// Shared by every vehicle (bearing-only and chameleon alike), and per vehicle:
/// PerVehicle(kTargetEstimate, v) (estimator -> its sensing, its control, the world).
inline constexpr std::string_view kTargetEstimate = "swarmtrack/target_estimate";
inline constexpr std::string_view kSetpoint = "swarmtrack/setpoint";
/// Liveness and health of every process (IDL Heartbeat, key (vehicle, process)), about 1 Hz.
inline constexpr std::string_view kHeartbeat = "swarmtrack/heartbeat";
inline constexpr std::string_view kClock = "swarmtrack/clock";  ///< lockstep tick, world only
/// Lockstep acknowledgements; on the wire one topic per process kind: StepDone(kind).
inline constexpr std::string_view kStepDone = "swarmtrack/step_done";

// --- chameleons (services/chameleon_*; common/chameleon/wire.h says what travels) ---
inline constexpr std::string_view kChameleonVehicleState = "swarmtrack/chameleon/vehicle_state";
/// Gimbal states; on the wire ChameleonCamera(v, c).
inline constexpr std::string_view kChameleonCamera = "swarmtrack/chameleon/camera";
/// Setpoints; on the wire ChameleonSetpoint(v).
inline constexpr std::string_view kChameleonSetpoint = "swarmtrack/chameleon/setpoint";

// --- videography drones (services/videography) ---
inline constexpr std::string_view kVideographyAssignment = "swarmtrack/videography/assignment";
inline constexpr std::string_view kVideographyTrajectory = "swarmtrack/videography/trajectory";
inline constexpr std::string_view kVideographyTarget = "swarmtrack/videography/target";
inline constexpr std::string_view kVideographyTargetPrediction = "swarmtrack/videography/target_prediction";

/// Topic of data that stays inside one vehicle (plus the world): `base` + "/v<vehicle>", e.g.
/// swarmtrack/observation/v3.
inline std::string PerVehicle(std::string_view base, std::uint64_t vehicle) {
  return std::string(base) + "/v" + std::to_string(vehicle);
}
/// StepDone topic of process kind `kind` (transport::ProcessKind as a number: 1 sensing, 2 estimator,
/// 3 control, 5 tool): swarmtrack/step_done/<kind>.
inline std::string StepDone(int kind) { return std::string(kStepDone) + "/" + std::to_string(kind); }
/// swarmtrack/chameleon/setpoint/v<vehicle>
inline std::string ChameleonSetpoint(std::uint64_t vehicle) { return PerVehicle(kChameleonSetpoint, vehicle); }
/// swarmtrack/chameleon/camera/v<vehicle>/c<camera>
inline std::string ChameleonCamera(std::uint64_t vehicle, std::size_t camera) {
  return PerVehicle(kChameleonCamera, vehicle) + "/c" + std::to_string(camera);
}
/// A topic's channel in a recording: "/" + topic.
inline std::string Channel(std::string_view topic) { return "/" + std::string(topic); }

/// What a DDS Security role may publish (its signed permissions, in its own partition): topic
/// expressions as DDS Security writes them, '*' first for the run's topic prefix, "{v}" standing for
/// the role's vehicle, a trailing "/*" for every topic below. Roles: those of deploy/security/
/// swarmtrack-security-init (world, recorder, replay, sensing, estimator, control,
/// chameleon-sensing, chameleon-control); an unknown role gets none.
inline std::vector<std::string> PublishGrants(std::string_view role) {
  const auto t = [](std::string_view name, std::string_view suffix = {}) {
    return "*" + std::string(name) + std::string(suffix);
  };
  const auto done = [](int kind) { return "*" + StepDone(kind); };
  const std::string v = "/v{v}";
  if (role == "world") return {t(kClock), t(kGroundTruth), t(kHeartbeat)};
  if (role == "sensing") return {t(kObservation, v), t(kVehicleState), done(1), t(kHeartbeat)};
  if (role == "estimator") return {t(kConsensus), t(kTargetEstimate, v), t(kTargetEstimate), done(2), t(kHeartbeat)};
  if (role == "control") return {t(kSetpoint), done(3), t(kHeartbeat)};
  if (role == "chameleon-sensing")
    return {t(kTargetEstimate), t(kChameleonCamera, v + "/*"), t(kChameleonVehicleState), done(1), t(kHeartbeat)};
  if (role == "chameleon-control") return {t(kChameleonSetpoint, v), done(3), t(kHeartbeat)};
  // What it replays: the world's clock and truth, the sensing topics (the bearing-only and the
  // chameleon ones), so that the estimators, controls and worlds downstream run live.
  if (role == "replay")
    return {t(kClock),       t(kObservation, "/*"),     t(kVehicleState),
            t(kGroundTruth), t(kChameleonCamera, "/*"), t(kChameleonVehicleState)};
  // Its lockstep acknowledgement alone (ProcessKind::kTool = 5): a world started with --recorder
  // waits for it. Receivers bind partition 'recorder' to the world's sender id (a ground tool).
  if (role == "recorder") return {done(5)};
  return {};
}

}  // namespace swarmtrack::protocol::topic
