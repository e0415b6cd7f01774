#pragma once
/// How chameleon target estimates, setpoints and camera states travel between processes (pure:
/// topic names and the packet <-> TargetReport mapping; the services own the transport).
///
/// Target estimates: protocol::TargetEstimatePacket on one topic per *target index*,
///   EstimateTopic(j) = "swarmtrack/chameleon/target_estimate/t<j>"   (j = 0-based, scenario order)
/// so that the target index is carried by the topic (TargetEstimatePacket has no target field).
/// Every chameleon publishes on the same per-target topics (DDS key = header.sender), so a control
/// process that reads EstimateTopic(j) sees every vehicle's estimate of target j. Per step every
/// target gets one packet, valid = false when that vehicle has no estimate: the receiver knows the
/// step is complete without a timeout. Fields: header.sender = vehicle id, header.stamp_ns =
/// step * T_m, step = k, stage = kTrack, position = geolocated (x, y) [m], velocity = (0, 0) (not
/// estimated), covariance = diag(s2, s2, kVelocityVariance, kVelocityVariance) with s2 the
/// per-axis geolocation variance [m^2].
/// Setpoints: transport SetpointPacket on SetpointTopic(v), vehicle = v, step = k + 1, position.
/// Camera/gimbal state: transport ObservationPacket on CameraTopic(v, i), one per tracking camera
///   and step: target_visible = its target is in its FOV, bearing_rad = pitch joint [rad],
///   yaw_rad = yaw joint [rad], gps_position = nodal point of the camera (W, m).
/// Vehicle state: protocol::VehicleStatePacket on kVehicleStateTopic (true pose, mode kTrack).

#include <cstdint>
#include <string>

#include "swarmtrack/chameleon/vehicle_model.h"
#include "swarmtrack/protocol/packets.h"

namespace swarmtrack::chameleon {

inline constexpr double kVelocityVariance = 1e6;  ///< "velocity unknown" [m^2/s^2]
inline constexpr const char* kVehicleStateTopic = "swarmtrack/chameleon/vehicle_state";

std::string EstimateTopic(std::uint32_t target);
std::string SetpointTopic(VehicleId vehicle);
std::string CameraTopic(VehicleId vehicle, std::size_t camera);

/// Packet for target `target` of `vehicle` at step k; `estimate` may be invalid.
protocol::TargetEstimatePacket EncodeEstimate(VehicleId vehicle, std::uint64_t step, double dt_s,
                                              const TargetEstimate& estimate, std::uint64_t sequence);

/// Checks what protocol::IsValid does not: a valid packet has a positive, isotropic position
/// variance and zero velocity. Writes the report when valid; false + reason otherwise.
bool DecodeEstimate(const protocol::TargetEstimatePacket& p, std::uint32_t target, TargetReport* report,
                    std::string* why);

}  // namespace swarmtrack::chameleon
