// Admission of packets off the wire (protocol/admission.h): step windows from both sides, writer
// binding with rebinding after silence, duplicates and conflicts per key.

#include "swarmtrack/protocol/admission.h"

#include <gtest/gtest.h>

#include "swarmtrack/protocol/packets.h"

namespace swarmtrack::protocol {
namespace {

TEST(StepWindow, BothSidesAndOverflow) {
  const StepWindow w{.behind = 0, .ahead = 1};
  std::string why;
  EXPECT_TRUE(w.Contains(10, 10));
  EXPECT_TRUE(w.Contains(11, 10));
  EXPECT_FALSE(w.Contains(12, 10, &why));
  EXPECT_NE(why.find("ahead"), std::string::npos) << why;
  EXPECT_FALSE(w.Contains(9, 10, &why));
  EXPECT_NE(why.find("behind"), std::string::npos) << why;
  EXPECT_FALSE(w.Contains(std::uint64_t{1} << 62, 10));
  EXPECT_FALSE(w.Contains(~std::uint64_t{0}, 0));
  EXPECT_TRUE(w.Contains(0, 0));
  const StepWindow wide{.behind = ~std::uint64_t{0}, .ahead = ~std::uint64_t{0}};
  EXPECT_TRUE(wide.Contains(~std::uint64_t{0}, 0));
  EXPECT_TRUE(wide.Contains(0, ~std::uint64_t{0}));
}

TEST(WriterPin, SecondWriterBesideALiveOneIsForeign) {
  WriterPin pin(3);
  EXPECT_EQ(pin.Check(2, 100, 0), WriterPin::Verdict::kAccept);
  EXPECT_EQ(pin.Bound(2), 100U);
  for (std::uint64_t k = 1; k < 50; ++k) {
    EXPECT_EQ(pin.Check(2, 100, k), WriterPin::Verdict::kAccept);
    EXPECT_EQ(pin.Check(2, 666, k), WriterPin::Verdict::kForeign) << "step " << k;
  }
  EXPECT_EQ(pin.foreign(), 49U);
  EXPECT_EQ(pin.Bound(2), 100U);
  // Other senders are bound independently.
  EXPECT_EQ(pin.Check(3, 666, 50), WriterPin::Verdict::kAccept);
}

TEST(WriterPin, RestartedWriterRebindsAfterSilence) {
  WriterPin pin(3);
  EXPECT_EQ(pin.Check(1, 7, 10), WriterPin::Verdict::kAccept);
  EXPECT_EQ(pin.Check(1, 8, 12), WriterPin::Verdict::kForeign);  // old one silent only 2 steps
  EXPECT_EQ(pin.Check(1, 8, 13), WriterPin::Verdict::kRebound);
  EXPECT_EQ(pin.Bound(1), 8U);
  EXPECT_EQ(pin.Check(1, 7, 13), WriterPin::Verdict::kForeign);  // the old writer is foreign now
  EXPECT_EQ(pin.rebound(), 1U);
}

TEST(WriterPin, NeverRebindsWhenZeroAndUnknownWriterPasses) {
  WriterPin pin(0);
  EXPECT_EQ(pin.Check(kWorldSender, 5, 0), WriterPin::Verdict::kAccept);
  EXPECT_EQ(pin.Check(kWorldSender, 6, 1000000), WriterPin::Verdict::kForeign);
  EXPECT_EQ(pin.Check(kWorldSender, 0, 3), WriterPin::Verdict::kAccept);
  EXPECT_EQ(pin.Bound(kWorldSender), 5U);
}

TEST(KeyLedger, DuplicateConflictAndForget) {
  KeyLedger l;
  EXPECT_EQ(l.Check(2, 10, 5, 0xAA), KeyLedger::Verdict::kNew);
  EXPECT_EQ(l.Check(2, 10, 5, 0xAA), KeyLedger::Verdict::kDuplicate);
  EXPECT_FALSE(l.Conflicted(2, 10, 5));
  EXPECT_EQ(l.Check(2, 10, 5, 0xBB), KeyLedger::Verdict::kConflict);
  EXPECT_TRUE(l.Conflicted(2, 10, 5));
  // Once conflicted, even the first copy again is a conflict: neither may be used.
  EXPECT_EQ(l.Check(2, 10, 5, 0xAA), KeyLedger::Verdict::kConflict);
  EXPECT_EQ(l.conflicts(), 2U);
  EXPECT_EQ(l.duplicates(), 1U);
  EXPECT_EQ(l.Check(3, 10, 5, 0xBB), KeyLedger::Verdict::kNew);  // another sender: its own key
  EXPECT_EQ(l.Check(2, 11, 0, 0xCC), KeyLedger::Verdict::kNew);
  l.Forget(11);
  EXPECT_EQ(l.size(), 1U);
  EXPECT_FALSE(l.Conflicted(2, 10, 5));
}

TEST(Fingerprint, ConsensusPacketMeaningNotStamps) {
  ConsensusPacket a;
  a.step = 4;
  a.round = 1;
  a.mass_size = 2;
  a.mass[0] = 1.0;
  a.mass[1] = 2.0;
  a.sender_position = Vec3(1, 2, 3);
  ConsensusPacket b = a;
  b.header.sequence = 99;
  b.send_mono_ns = 12345;
  EXPECT_EQ(Fingerprint(a), Fingerprint(b));
  b.mass[1] = 2.5;
  EXPECT_NE(Fingerprint(a), Fingerprint(b));
  b = a;
  b.step = 5;
  EXPECT_NE(Fingerprint(a), Fingerprint(b));
}

}  // namespace
}  // namespace swarmtrack::protocol
