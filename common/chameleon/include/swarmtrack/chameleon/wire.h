#pragma once
/// How chameleon target estimates, setpoints and camera states travel between processes (pure:
/// which topic carries what (names from protocol/topic_names.h) and the packet <-> TargetReport
/// mapping; the services own the transport).
///
/// Target estimates: protocol::TargetEstimatePacket on the shared topic
///   kSharedEstimateTopic = protocol::topic::kTargetEstimate   (DDS key: sender, target)
/// where every vehicle that shares estimates publishes, chameleons and bearing-only estimators
/// alike, so a control process sees every vehicle's estimate of every target. `target` is the
/// target id: a chameleon's target j is the scenario's j-th [[targets]] entry; the bearing-only
/// world's target is id 0. Per step a chameleon publishes one packet per target, valid = false
/// when it has no estimate, so a receiver knows the step is complete without a timeout. Chameleon
/// fields: header.sender = vehicle id, header.stamp_ns = step * T_m (simulation time: the rule
/// that matches estimates of vehicles running at different rates), step = k, stage = kTrack,
/// position = geolocated (x, y) [m], velocity = (0, 0) with variance kVelocityVariance (not
/// estimated), covariance = diag(s2, s2, kVelocityVariance, kVelocityVariance) with s2 the per-axis
/// geolocation variance [m^2]. Bearing-only packets carry their DKF velocity and full covariance.
/// Setpoints: transport SetpointPacket on SetpointTopic(v), vehicle = v, step = k + 1, position.
/// Camera/gimbal state: transport ObservationPacket on CameraTopic(v, i), one per tracking camera
///   and step: target_visible = its target is in its FOV, gimbal_yaw_rad / gimbal_roll_rad /
///   gimbal_pitch_rad = the joint angles [rad] (gimbal.h), bearing_rad = yaw_rad = NaN (a
///   gimballed camera measures neither), gps_position = nodal point of the camera (W, m).
/// Vehicle state: protocol::VehicleStatePacket on kVehicleStateTopic (true pose, mode kTrack).

#include <cstdint>
#include <string>
#include <string_view>

#include "swarmtrack/chameleon/vehicle_model.h"
#include "swarmtrack/protocol/packets.h"
#include "swarmtrack/protocol/topic_names.h"

namespace swarmtrack::chameleon {

inline constexpr double kVelocityVariance = 1e6;  ///< "velocity unknown" [m^2/s^2]
inline constexpr std::string_view kVehicleStateTopic = protocol::topic::kChameleonVehicleState;
inline constexpr std::string_view kSharedEstimateTopic = protocol::topic::kTargetEstimate;

std::string SetpointTopic(VehicleId vehicle);
std::string CameraTopic(VehicleId vehicle, std::size_t camera);

/// Packet for target `target` of `vehicle` at step k; `estimate` may be invalid.
protocol::TargetEstimatePacket EncodeEstimate(VehicleId vehicle, std::uint32_t target, std::uint64_t step,
                                              double dt_s, const TargetEstimate& estimate, std::uint64_t sequence);

/// Checks what protocol::IsValid does not (a positive definite position covariance with variances
/// in (0, 1e8) m^2, a positive semi-definite velocity block when the velocity is known: variance
/// < kVelocityVariance / 2) and converts; an error (ErrorCode::kInvalidInput, the reason in its
/// message) otherwise. Accepts chameleon and bearing-only packets alike.
core::Result<TargetReport> DecodeEstimate(const protocol::TargetEstimatePacket& p);

}  // namespace swarmtrack::chameleon
