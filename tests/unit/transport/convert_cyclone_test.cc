// Neutral <-> Cyclone DDS conversion.

#include <gtest/gtest.h>

#include "cyclone/convert.h"
#include "samples.h"

#define VENDOR_NS ::swarmtrack::transport::cyclone
#define CONSENSUS_FIELD(obj, f) (obj).f
#include "convert_test.inc"

namespace swarmtrack::transport {
namespace {

TEST(ConvertCyclone, TypeNamesAreTheInteropNames) {
  EXPECT_STREQ(cyclone::Wire<ConsensusPacket>::Descriptor()->m_typename, "swarmtrack::msg::Consensus");
  EXPECT_STREQ(cyclone::Wire<StepDonePacket>::Descriptor()->m_typename, "swarmtrack::msg::StepDone");
}

}  // namespace
}  // namespace swarmtrack::transport
