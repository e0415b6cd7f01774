// Conversion tests written once for both vendors: the including file defines VENDOR_NS (the
// backend's conversion namespace) and includes the vendor's convert.h.

namespace swarmtrack::transport {
namespace {

using testing::Dump;
namespace v = VENDOR_NS;

template <typename T>
T RoundTrip(const T& in) {
  typename v::Wire<T>::Type wire{};
  std::string why;
  EXPECT_TRUE(v::ToWire(in, wire, &why)) << why;
  T out;
  EXPECT_TRUE(v::FromWire(wire, out, &why)) << why;
  return out;
}

TEST(Convert, EveryFieldOfEveryMessageRoundTrips) {
  EXPECT_EQ(Dump(RoundTrip(testing::MakeVehicleState())), Dump(testing::MakeVehicleState()));
  EXPECT_EQ(Dump(RoundTrip(testing::MakeObservation())), Dump(testing::MakeObservation()));
  EXPECT_EQ(Dump(RoundTrip(testing::MakeConsensus())), Dump(testing::MakeConsensus()));
  EXPECT_EQ(Dump(RoundTrip(testing::MakeTargetEstimate())), Dump(testing::MakeTargetEstimate()));
  EXPECT_EQ(Dump(RoundTrip(testing::MakeSetpoint())), Dump(testing::MakeSetpoint()));
  EXPECT_EQ(Dump(RoundTrip(testing::MakeHeartbeat())), Dump(testing::MakeHeartbeat()));
  EXPECT_EQ(Dump(RoundTrip(testing::MakeClockTick())), Dump(testing::MakeClockTick()));
  EXPECT_EQ(Dump(RoundTrip(testing::MakeStepDone())), Dump(testing::MakeStepDone()));
  EXPECT_EQ(Dump(RoundTrip(testing::MakeGroundTruth())), Dump(testing::MakeGroundTruth()));
}

TEST(Convert, VideographyMessagesRoundTripAndUnusedEntriesAreNotCarried) {
  EXPECT_EQ(Dump(RoundTrip(testing::MakeShotAssignment())), Dump(testing::MakeShotAssignment()));
  EXPECT_EQ(Dump(RoundTrip(testing::MakePredictedTrajectory())), Dump(testing::MakePredictedTrajectory()));
  EXPECT_EQ(Dump(RoundTrip(testing::MakeFilmedTarget())), Dump(testing::MakeFilmedTarget()));
  EXPECT_EQ(Dump(RoundTrip(testing::MakeTargetPrediction())), Dump(testing::MakeTargetPrediction()));
  auto tp = testing::MakeTargetPrediction();
  tp.point_count = 20;  // the horizon N = 20: the rest is not carried
  EXPECT_EQ(RoundTrip(tp).points[25], Vec3::Zero());
  EXPECT_EQ(RoundTrip(tp).headings[25], 0.0);
  EXPECT_EQ(Dump(RoundTrip(tp)), Dump(tp));
  auto p = testing::MakePredictedTrajectory();
  p.point_count = 3;
  EXPECT_EQ(RoundTrip(p).points[5], Vec3::Zero());
  // Counts beyond the arrays and a key that is not the sender are rejected both ways.
  std::string why;
  p.point_count = 65;
  typename v::Wire<PredictedTrajectoryPacket>::Type pw{};
  EXPECT_FALSE(v::ToWire(p, pw, &why));
  p.point_count = 3;
  ASSERT_TRUE(v::ToWire(p, pw, &why)) << why;
  PredictedTrajectoryPacket back;
  CONSENSUS_FIELD(pw, drone) = 5;
  EXPECT_FALSE(v::FromWire(pw, back, &why));
  auto a = testing::MakeShotAssignment();
  typename v::Wire<ShotAssignmentPacket>::Type aw{};
  a.entries[3].reference_count = 41;
  EXPECT_FALSE(v::ToWire(a, aw, &why));
  a.entry_count = 33;
  EXPECT_FALSE(v::ToWire(a, aw, &why));
}

TEST(Convert, FullConsensusAndTruthArraysRoundTrip) {
  auto c = testing::MakeConsensus();
  c.mass_size = 32;
  for (std::size_t i = 0; i < 32; ++i) c.mass[i] = -1.0 / static_cast<double>(i + 1);
  EXPECT_EQ(Dump(RoundTrip(c)), Dump(c));
  auto g = testing::MakeGroundTruth();
  g.target_count = static_cast<std::uint8_t>(kMaxTruthTargets);
  g.vehicle_count = static_cast<std::uint8_t>(kMaxTruthVehicles);
  EXPECT_EQ(Dump(RoundTrip(g)), Dump(g));
}

TEST(Convert, MassBeyondSizeIsNotCarried) {
  auto c = testing::MakeConsensus();
  c.mass_size = 2;
  c.mass[5] = 42.0;  // unused entry: not sent, arrives as 0
  const auto out = RoundTrip(c);
  EXPECT_EQ(out.mass[1], c.mass[1]);
  EXPECT_EQ(out.mass[5], 0.0);
}

TEST(Convert, OversizedOrOutOfRangeInputIsRejected) {
  std::string why;
  // Outgoing: the wire cannot carry more than 32 mass entries.
  auto c = testing::MakeConsensus();
  c.mass_size = 33;
  v::Wire<ConsensusPacket>::Type cw{};
  EXPECT_FALSE(v::ToWire(c, cw, &why));
  // Incoming: sizes, enumerations and keys are checked.
  c.mass_size = 3;
  ASSERT_TRUE(v::ToWire(c, cw, &why));
  ConsensusPacket out;
  CONSENSUS_FIELD(cw, mass_size) = 33;
  EXPECT_FALSE(v::FromWire(cw, out, &why));
  EXPECT_NE(why.find("mass_size"), std::string::npos);
  CONSENSUS_FIELD(cw, mass_size) = 3;
  CONSENSUS_FIELD(cw, exchange) = 3;
  EXPECT_FALSE(v::FromWire(cw, out, &why));
  CONSENSUS_FIELD(cw, exchange) = 1;
  CONSENSUS_FIELD(cw, vehicle) = 99;  // key disagrees with header.sender: wrong sender
  EXPECT_FALSE(v::FromWire(cw, out, &why));
  EXPECT_NE(why.find("header.sender"), std::string::npos);
  CONSENSUS_FIELD(cw, vehicle) = c.header.sender;
  EXPECT_TRUE(v::FromWire(cw, out, &why)) << why;

  auto g = testing::MakeGroundTruth();
  v::Wire<GroundTruthPacket>::Type gw{};
  g.vehicle_count = 65;
  EXPECT_FALSE(v::ToWire(g, gw, &why));
  g.vehicle_count = 1;
  ASSERT_TRUE(v::ToWire(g, gw, &why));
  GroundTruthPacket gout;
  CONSENSUS_FIELD(gw, target_count) = 9;
  EXPECT_FALSE(v::FromWire(gw, gout, &why));

  auto vs = testing::MakeVehicleState();
  v::Wire<VehicleStatePacket>::Type vw{};
  ASSERT_TRUE(v::ToWire(vs, vw, &why));
  CONSENSUS_FIELD(vw, mode) = 7;
  VehicleStatePacket vout;
  EXPECT_FALSE(v::FromWire(vw, vout, &why));

  auto hb = testing::MakeHeartbeat();
  v::Wire<HeartbeatPacket>::Type hw{};
  ASSERT_TRUE(v::ToWire(hb, hw, &why));
  CONSENSUS_FIELD(hw, state) = 200;
  HeartbeatPacket hout;
  EXPECT_FALSE(v::FromWire(hw, hout, &why));
}

}  // namespace
}  // namespace swarmtrack::transport
