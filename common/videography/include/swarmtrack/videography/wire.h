#pragma once
/// The videography step classes (flight_steps.h) <-> their messages (protocol/videography_packets.h),
/// exactly: every double is copied, never recomputed, so a distributed lockstep run flies what the
/// in-process run flies. Pure (no DDS); target swarmtrack::videography_wire.

#include <cstdint>
#include <string>
#include <vector>

#include "swarmtrack/protocol/videography_packets.h"
#include "swarmtrack/videography/flight_steps.h"

namespace swarmtrack::videography {

/// The plan's assignment as the planner publishes it: every drone's schedule (ScheduleOf). An error
/// (ErrorCode::kDoesNotFit) when it does not fit the message (more than 32 shots assigned, a
/// reference window longer than 40 grid points, more than 16 drones) or the plan has no assignment.
core::Result<protocol::ShotAssignmentPacket> EncodeAssignment(const Plan& plan, int drones, std::size_t shots,
                                                              std::uint64_t sequence);
/// Every drone's schedule from an assignment (which must pass protocol::IsValid) for a scenario with
/// `drones` drones and `shots` shots; an error (ErrorCode::kDoesNotFit) when the two disagree or a
/// schedule is not valid (DroneSchedule::IsValid).
core::Result<std::vector<DroneSchedule>> DecodeAssignment(const protocol::ShotAssignmentPacket& p, int drones,
                                                          std::size_t shots);

protocol::PredictedTrajectoryPacket EncodeStep(int drone, const DroneStepOutput& o, bool solved, double dt_s,
                                               std::uint64_t sequence);
/// The step output a message carries (`solved` = it holds an MPC solve, not only the final state).
DroneStepOutput DecodeStep(const protocol::PredictedTrajectoryPacket& p, bool* solved);
/// The prediction a message carries, as a peer uses it.
PeerPrediction PredictionOf(const protocol::PredictedTrajectoryPacket& p);

protocol::FilmedTargetPacket EncodeTarget(const TargetState& t, std::uint64_t step, bool stop, std::uint64_t sequence);
TargetState DecodeTarget(const protocol::FilmedTargetPacket& p);

/// Drone `drone`'s sensing of step k as its sensing process publishes it (stop: the run is over,
/// no prediction). An error (ErrorCode::kDoesNotFit) when the horizon does not fit the message (64).
core::Result<protocol::TargetPredictionPacket> EncodePrediction(int drone, const TargetPrediction& t, bool stop,
                                                                std::uint64_t sequence);
/// The sensing's output a message carries (`stop` gets the message's stop).
TargetPrediction DecodePrediction(const protocol::TargetPredictionPacket& p, bool* stop);

}  // namespace swarmtrack::videography
