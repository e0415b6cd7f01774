// Declarations of the vendor conversions (see convert_impl.inc). Include inside the vendor's
// namespace with ST_T(Name) defined.
bool ToWire(const protocol::VehicleStatePacket& in, ST_T(VehicleState)& out, std::string* why);
bool FromWire(const ST_T(VehicleState)& in, protocol::VehicleStatePacket& out, std::string* why);
bool ToWire(const protocol::ObservationPacket& in, ST_T(Observation)& out, std::string* why);
bool FromWire(const ST_T(Observation)& in, protocol::ObservationPacket& out, std::string* why);
bool ToWire(const protocol::ConsensusPacket& in, ST_T(Consensus)& out, std::string* why);
bool FromWire(const ST_T(Consensus)& in, protocol::ConsensusPacket& out, std::string* why);
bool ToWire(const protocol::TargetEstimatePacket& in, ST_T(TargetEstimate)& out, std::string* why);
bool FromWire(const ST_T(TargetEstimate)& in, protocol::TargetEstimatePacket& out, std::string* why);
bool ToWire(const SetpointPacket& in, ST_T(Setpoint)& out, std::string* why);
bool FromWire(const ST_T(Setpoint)& in, SetpointPacket& out, std::string* why);
bool ToWire(const HeartbeatPacket& in, ST_T(Heartbeat)& out, std::string* why);
bool FromWire(const ST_T(Heartbeat)& in, HeartbeatPacket& out, std::string* why);
bool ToWire(const ClockTickPacket& in, ST_T(ClockTick)& out, std::string* why);
bool FromWire(const ST_T(ClockTick)& in, ClockTickPacket& out, std::string* why);
bool ToWire(const StepDonePacket& in, ST_T(StepDone)& out, std::string* why);
bool FromWire(const ST_T(StepDone)& in, StepDonePacket& out, std::string* why);
bool ToWire(const GroundTruthPacket& in, ST_T(GroundTruth)& out, std::string* why);
bool FromWire(const ST_T(GroundTruth)& in, GroundTruthPacket& out, std::string* why);
bool ToWire(const protocol::ShotAssignmentPacket& in, ST_T(ShotAssignment)& out, std::string* why);
bool FromWire(const ST_T(ShotAssignment)& in, protocol::ShotAssignmentPacket& out, std::string* why);
bool ToWire(const protocol::PredictedTrajectoryPacket& in, ST_T(PredictedTrajectory)& out, std::string* why);
bool FromWire(const ST_T(PredictedTrajectory)& in, protocol::PredictedTrajectoryPacket& out, std::string* why);
bool ToWire(const protocol::FilmedTargetPacket& in, ST_T(FilmedTarget)& out, std::string* why);
bool FromWire(const ST_T(FilmedTarget)& in, protocol::FilmedTargetPacket& out, std::string* why);
bool ToWire(const protocol::TargetPredictionPacket& in, ST_T(TargetPrediction)& out, std::string* why);
bool FromWire(const ST_T(TargetPrediction)& in, protocol::TargetPredictionPacket& out, std::string* why);
