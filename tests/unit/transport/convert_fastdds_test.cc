// Neutral <-> Fast DDS conversion, plus CDR serialization through the generated TopicDataType
// (full and truncated payloads).

#include <gtest/gtest.h>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "fastdds/convert.h"
#include "samples.h"

#define VENDOR_NS ::swarmtrack::transport::fastdds
#define CONSENSUS_FIELD(obj, f) (obj).f()
#include "convert_test.inc"

namespace swarmtrack::transport {
namespace {

template <typename T>
void CdrRoundTrip(const T& in) {
  typename fastdds::Wire<T>::Type wire;
  typename fastdds::Wire<T>::PubSub type;
  std::string why;
  ASSERT_TRUE(fastdds::ToWire(in, wire, &why)) << why;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  ASSERT_TRUE(type.serialize(&wire, &payload));
  typename fastdds::Wire<T>::Type back;
  ASSERT_TRUE(type.deserialize(&payload, &back));
  T out;
  ASSERT_TRUE(fastdds::FromWire(back, out, &why)) << why;
  EXPECT_EQ(Dump(out), Dump(in));
  // Truncated payload: the generated deserializer must refuse it, not read past the end.
  payload.length = payload.length / 2;
  typename fastdds::Wire<T>::Type cut;
  EXPECT_FALSE(type.deserialize(&payload, &cut));
}

TEST(ConvertFastDds, CdrRoundTripAndTruncation) {
  CdrRoundTrip(testing::MakeVehicleState());
  CdrRoundTrip(testing::MakeObservation());
  CdrRoundTrip(testing::MakeConsensus());
  CdrRoundTrip(testing::MakeTargetEstimate());
  CdrRoundTrip(testing::MakeSetpoint());
  CdrRoundTrip(testing::MakeHeartbeat());
  CdrRoundTrip(testing::MakeClockTick());
  CdrRoundTrip(testing::MakeStepDone());
  CdrRoundTrip(testing::MakeGroundTruth());
  CdrRoundTrip(testing::MakeShotAssignment());
  CdrRoundTrip(testing::MakePredictedTrajectory());
  CdrRoundTrip(testing::MakeFilmedTarget());
  CdrRoundTrip(testing::MakeTargetPrediction());
}

TEST(ConvertFastDds, TypeNamesAreTheInteropNames) {
  EXPECT_EQ(fastdds::Wire<ConsensusPacket>::PubSub().getName(), std::string("swarmtrack::msg::Consensus"));
  EXPECT_EQ(fastdds::Wire<StepDonePacket>::PubSub().getName(), std::string("swarmtrack::msg::StepDone"));
}

}  // namespace
}  // namespace swarmtrack::transport
