// Per-endpoint behaviour that every vendor must show identically: a reader with
// ignore_own_participant never sees its own participant's samples (but does see everyone
// else's), keyed topics hold far more than Fast DDS's default of 10 instances, and WaitFor(count)
// wakes once `count` samples arrived, not before (unless timed out), without losing any.

#include <gtest/gtest.h>

#include <chrono>
#include <set>
#include <string>

#include "swarmtrack/transport/transport.h"

namespace swarmtrack::transport {
namespace {

using namespace std::chrono_literals;

struct Case {
  Vendor vendor;
  std::uint32_t domain;
};

std::unique_ptr<Transport> Make(const Case& c, const std::string& name) {
  TransportOptions o;
  o.domain_id = c.domain;
  o.topic_prefix = "endpoint_options/";
  o.name = name;
  auto t = MakeTransport(c.vendor, o);
  EXPECT_TRUE(t.ok()) << (t.ok() ? "" : t.error().ToString());
  return t.ok() ? std::move(t).value() : nullptr;
}

ConsensusPacket Packet(VehicleId sender, std::uint64_t step) {
  ConsensusPacket p;
  p.header.sender = sender;
  p.header.sequence = step + 1;
  p.step = step;
  p.sender_position = Vec3(1.0, 2.0, 3.0);
  p.mass_size = 1;
  p.mass[0] = 1.0;
  return p;
}

/// Takes until `want` samples arrived or 10 s passed (event-driven: Wait blocks on the reader).
template <typename T>
std::vector<T> TakeAtLeast(Reader<T>& r, std::size_t want) {
  std::vector<T> all;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (all.size() < want && std::chrono::steady_clock::now() < deadline) {
    auto got = r.WaitTake(100ms);
    if (!got.ok()) break;
    for (auto& s : got.value()) all.push_back(s);
  }
  return all;
}

class EndpointOptionsTest : public ::testing::TestWithParam<Case> {};

// A topic prefix Cyclone DDS cannot take in a topic name is refused at the participant, naming the
// prefix (it used to fail only at the first endpoint, reported by a service as "endpoint creation
// failed"); Fast DDS and in-process take it.
TEST_P(EndpointOptionsTest, TopicPrefixCycloneCannotTakeIsNamed) {
  TransportOptions o;
  o.domain_id = GetParam().domain;
  o.topic_prefix = "run-1/";
  o.name = "bad-prefix";
  auto t = MakeTransport(GetParam().vendor, o);
  if (GetParam().vendor != Vendor::kCycloneDds) {
    ASSERT_TRUE(t.ok()) << t.error().ToString();
    EXPECT_TRUE(t.value()->CreateReader<ConsensusPacket>().ok());
    return;
  }
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.error().ToString().find("topic prefix 'run-1/'"), std::string::npos) << t.error().ToString();
  o.topic_prefix = "1run/";
  EXPECT_FALSE(MakeTransport(GetParam().vendor, o).ok());
}

TEST_P(EndpointOptionsTest, ReaderIgnoresItsOwnParticipant) {
  auto a = Make(GetParam(), "a");
  auto b = Make(GetParam(), "b");
  ASSERT_TRUE(a && b);
  EndpointOptions ignore;
  ignore.ignore_own_participant = true;
  auto wa = a->CreateWriter<ConsensusPacket>();
  auto wb = b->CreateWriter<ConsensusPacket>();
  auto ra = a->CreateReader<ConsensusPacket>(ignore);
  auto ra_all = a->CreateReader<ConsensusPacket>();
  ASSERT_TRUE(wa.ok() && wb.ok() && ra.ok() && ra_all.ok());
  // The own writer still counts as matched.
  ASSERT_TRUE((*ra)->WaitForWriters(2, 10s).value());
  ASSERT_TRUE((*ra_all)->WaitForWriters(2, 10s).value());
  ASSERT_TRUE((*wa)->WaitForReaders(2, 10s).value());
  ASSERT_TRUE((*wb)->WaitForReaders(2, 10s).value());
  for (std::uint64_t k = 0; k < 5; ++k) {
    ASSERT_TRUE((*wa)->Write(Packet(1, k)).ok());
    ASSERT_TRUE((*wb)->Write(Packet(2, k)).ok());
  }
  // The unfiltered reader sees all 10 (so everything was sent and delivered) ...
  EXPECT_EQ(TakeAtLeast(**ra_all, 10).size(), 10U);
  // ... and the filtered one only b's 5; reliable + volatile + in-order per writer, so once b's
  // last sample arrived a's (written before it) would have arrived too.
  const auto got = TakeAtLeast(**ra, 5);
  ASSERT_EQ(got.size(), 5U);
  for (const auto& p : got) EXPECT_EQ(p.header.sender, 2U);
  EXPECT_EQ((*ra)->Take().value().size(), 0U);
  EXPECT_EQ((*ra)->Total().received, 5U);  // own samples are not even counted
}

TEST_P(EndpointOptionsTest, KeyedTopicHoldsManyInstances) {
  auto a = Make(GetParam(), "a");
  auto b = Make(GetParam(), "b");
  ASSERT_TRUE(a && b);
  // vehicle_state-like: one instance per sender; 200 instances, keep-last 1 each, reliable so that
  // nothing may be lost.
  EndpointOptions o;
  o.qos = Qos{Reliability::kReliable, Durability::kVolatile, History::kKeepLast, 1};
  auto w = a->CreateWriter<ConsensusPacket>(o);
  auto r = b->CreateReader<ConsensusPacket>(o);
  ASSERT_TRUE(w.ok() && r.ok());
  ASSERT_TRUE((*w)->WaitForReaders(1, 10s).value());
  ASSERT_TRUE((*r)->WaitForWriters(1, 10s).value());
  constexpr VehicleId kInstances = 200;
  for (VehicleId v = 0; v < kInstances; ++v) ASSERT_TRUE((*w)->Write(Packet(v, 0)).ok());
  const auto got = TakeAtLeast(**r, kInstances);
  std::set<VehicleId> senders;
  for (const auto& p : got) senders.insert(p.header.sender);
  EXPECT_EQ(senders.size(), kInstances);
}

TEST_P(EndpointOptionsTest, WaitForWakesOnceCountArrived) {
  auto a = Make(GetParam(), "a");
  auto b = Make(GetParam(), "b");
  ASSERT_TRUE(a && b);
  EndpointOptions o;
  o.topic = "wait_for";
  auto w = a->CreateWriter<ConsensusPacket>(o);
  auto r = b->CreateReader<ConsensusPacket>(o);
  ASSERT_TRUE(w.ok() && r.ok());
  ASSERT_TRUE((*w)->WaitForReaders(1, 10s).value());
  ASSERT_TRUE((*r)->WaitForWriters(1, 10s).value());
  // Nothing there: times out, nothing available.
  auto none = (*r)->WaitFor(3, 50ms);
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none.value());
  // Three written: the wait for three returns (long before its timeout) and all three are taken,
  // possibly over more than one Take if the wake came with the last still in the vendor.
  for (std::uint64_t k = 0; k < 3; ++k) ASSERT_TRUE((*w)->Write(Packet(1, k)).ok());
  const auto t0 = std::chrono::steady_clock::now();
  auto three = (*r)->WaitFor(3, 20s);
  ASSERT_TRUE(three.ok());
  EXPECT_TRUE(three.value());
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 15s);
  EXPECT_EQ(TakeAtLeast(**r, 3).size(), 3U);
  // Two more, known to have arrived (taken one by one), then two again: a wait for three must run
  // to its timeout and still report the two that are there.
  for (std::uint64_t k = 3; k < 5; ++k) ASSERT_TRUE((*w)->Write(Packet(1, k)).ok());
  EXPECT_EQ(TakeAtLeast(**r, 2).size(), 2U);
  for (std::uint64_t k = 5; k < 7; ++k) ASSERT_TRUE((*w)->Write(Packet(1, k)).ok());
  // Both arrived (counted since the last Take, not taken): the wait below has them from its start.
  auto both = (*r)->WaitFor(2, 10s);
  ASSERT_TRUE(both.ok());
  ASSERT_TRUE(both.value()) << "the two samples never arrived";
  const auto t1 = std::chrono::steady_clock::now();
  auto two = (*r)->WaitTake(3, 300ms);
  ASSERT_TRUE(two.ok());
  EXPECT_GE(std::chrono::steady_clock::now() - t1, 300ms) << "returned before its timeout with 2 of 3";
  EXPECT_FALSE(two.value().empty()) << "ran to its timeout but reported none of the two that are there";
  auto rest = TakeAtLeast(**r, 2 - std::min<std::size_t>(2, two.value().size()));
  EXPECT_EQ(two.value().size() + rest.size(), 2U);
}

// A reader that matches a transient-local keep-last-4 writer after it wrote 6 samples of one
// instance gets the last 4, as a recorder or a restarted process joining a swarm does. Cyclone
// keeps for late joiners its durability-service history (keep-last 1 unless set), not the writer's
// history; before the transport set it, a Cyclone writer gave a late reader the last sample only.
TEST_P(EndpointOptionsTest, LateReaderGetsTheTransientLocalHistory) {
  auto a = Make(GetParam(), "a");
  auto b = Make(GetParam(), "b");
  ASSERT_TRUE(a && b);
  EndpointOptions wo;
  wo.topic = "late_reader";
  wo.qos = Qos{Reliability::kReliable, Durability::kTransientLocal, History::kKeepLast, 4};
  auto w = a->CreateWriter<ConsensusPacket>(wo);
  ASSERT_TRUE(w.ok());
  for (std::uint64_t k = 0; k < 6; ++k) ASSERT_TRUE((*w)->Write(Packet(1, k)).ok());
  EndpointOptions ro = wo;
  ro.qos->history = History::kKeepAll;  // as the recorder reads
  auto r = b->CreateReader<ConsensusPacket>(ro);
  ASSERT_TRUE(r.ok());
  ASSERT_TRUE((*r)->WaitForWriters(1, 10s).value());
  const auto got = TakeAtLeast(**r, 4);
  std::vector<std::uint64_t> steps;
  for (const auto& p : got) steps.push_back(p.step);
  EXPECT_EQ(steps, (std::vector<std::uint64_t>{2, 3, 4, 5}));
}

// Per-step data (QosClass::kExchange, every endpoint's default for consensus, observations,
// estimates, truth) written before its reader matched still reaches that reader: a process that
// saw its peers' writers and started the step before they saw its reader gets their step-0 data
// (QOS.md, "Why"). With the class volatile, the reader got nothing and this test fails.
TEST_P(EndpointOptionsTest, ExchangeDataWrittenBeforeTheReaderMatchedReachesIt) {
  auto a = Make(GetParam(), "a");
  auto b = Make(GetParam(), "b");
  ASSERT_TRUE(a && b);
  auto w = a->CreateWriter<ConsensusPacket>();
  ASSERT_TRUE(w.ok());
  for (std::uint64_t k = 0; k < 3; ++k) ASSERT_TRUE((*w)->Write(Packet(1, k)).ok());
  auto r = b->CreateReader<ConsensusPacket>();
  ASSERT_TRUE(r.ok());
  ASSERT_TRUE((*r)->WaitForWriters(1, 10s).value());
  const auto got = TakeAtLeast(**r, 3);
  std::vector<std::uint64_t> steps;
  for (const auto& p : got) steps.push_back(p.step);
  EXPECT_EQ(steps, (std::vector<std::uint64_t>{0, 1, 2}));
}

INSTANTIATE_TEST_SUITE_P(Vendors, EndpointOptionsTest,
                         ::testing::Values(Case{Vendor::kInProcess, 0}, Case{Vendor::kFastDds, 181},
                                           Case{Vendor::kCycloneDds, 182}),
                         [](const auto& param_info) { return std::string(ToString(param_info.param.vendor)); });

}  // namespace
}  // namespace swarmtrack::transport
