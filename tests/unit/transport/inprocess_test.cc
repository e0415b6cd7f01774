// In-process transport semantics: fan-out, QoS depth per key, durability, matching, isolation,
// waiting, and the generic reader pipeline (validation, radio range, seeded loss, counters).

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "samples.h"
#include "swarmtrack/transport/transport.h"

namespace swarmtrack::transport {
namespace {

using namespace std::chrono_literals;
using testing::Dump;

std::unique_ptr<Transport> Make(std::uint32_t domain, std::string partition = "") {
  TransportOptions o;
  o.domain_id = domain;
  o.partition = std::move(partition);
  auto t = MakeTransport(Vendor::kInProcess, o);
  EXPECT_TRUE(t.ok());
  return std::move(t).value();
}

EndpointOptions WithQos(const Qos& q) {
  EndpointOptions o;
  o.qos = q;
  return o;
}
EndpointOptions WithTopic(const std::string& name) {
  EndpointOptions o;
  o.topic = name;
  return o;
}

template <typename T>
std::unique_ptr<Writer<T>> W(Transport& t, EndpointOptions o = {}) {
  auto w = t.CreateWriter<T>(o);
  EXPECT_TRUE(w.ok()) << (w.ok() ? "" : w.error().ToString());
  return std::move(w).value();
}
template <typename T>
std::unique_ptr<Reader<T>> R(Transport& t, EndpointOptions o = {}) {
  auto r = t.CreateReader<T>(o);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().ToString());
  return std::move(r).value();
}

TEST(InProcessTransport, FanOutToEveryReaderOfTheTopic) {
  auto a = Make(1);
  auto b = Make(1);
  auto w = W<ConsensusPacket>(*a);
  auto r1 = R<ConsensusPacket>(*a);
  auto r2 = R<ConsensusPacket>(*b);
  auto other = R<ObservationPacket>(*b);
  EXPECT_EQ(w->MatchedReaders().value(), 2U);
  const auto m = testing::MakeConsensus();
  ASSERT_TRUE(w->Write(m).ok());
  for (auto* r : {r1.get(), r2.get()}) {
    auto got = r->Take();
    ASSERT_TRUE(got.ok());
    ASSERT_EQ(got->size(), 1U);
    EXPECT_EQ(Dump((*got)[0]), Dump(m));
    EXPECT_TRUE(r->Take()->empty()) << "Take returns only new samples";
  }
  EXPECT_TRUE(other->Take()->empty());
}

TEST(InProcessTransport, KeepLastDepthIsPerKey) {
  auto t = Make(2);
  auto w = W<VehicleStatePacket>(*t);   // state: best-effort keep-last 1 per key
  auto r = R<VehicleStatePacket>(*t);
  for (std::uint64_t s = 0; s < 5; ++s) {
    ASSERT_TRUE(w->Write(testing::MakeVehicleState(1, s)).ok());
    ASSERT_TRUE(w->Write(testing::MakeVehicleState(2, s)).ok());
  }
  auto got = r->Take().value();
  ASSERT_EQ(got.size(), 2U);
  EXPECT_EQ(got[0].header.sender, 1U);
  EXPECT_EQ(got[0].header.sequence, 1004U);
  EXPECT_EQ(got[1].header.sender, 2U);
  EXPECT_EQ(got[1].header.sequence, 1004U);

  auto deep = R<VehicleStatePacket>(*t, WithQos(Qos{Reliability::kBestEffort, Durability::kVolatile,
                                                    History::kKeepLast, 3}));
  for (std::uint64_t s = 0; s < 5; ++s) ASSERT_TRUE(w->Write(testing::MakeVehicleState(1, s)).ok());
  got = deep->Take().value();
  ASSERT_EQ(got.size(), 3U);
  EXPECT_EQ(got.front().header.sequence, 1002U);
  EXPECT_EQ(got.back().header.sequence, 1004U);
}

TEST(InProcessTransport, TransientLocalReachesLateJoiners) {
  auto t = Make(3);
  auto w = W<SetpointPacket>(*t);       // command: reliable transient-local keep-last 1 per key
  ASSERT_TRUE(w->Write(testing::MakeSetpoint(1, 1)).ok());
  ASSERT_TRUE(w->Write(testing::MakeSetpoint(1, 2)).ok());
  ASSERT_TRUE(w->Write(testing::MakeSetpoint(2, 3)).ok());
  auto late = R<SetpointPacket>(*t);
  auto got = late->Take().value();
  ASSERT_EQ(got.size(), 2U);
  EXPECT_EQ(Dump(got[0]), Dump(testing::MakeSetpoint(1, 2)));
  EXPECT_EQ(Dump(got[1]), Dump(testing::MakeSetpoint(2, 3)));

  auto w2 = W<ConsensusPacket>(*t);     // exchange: transient-local keep-last 32 per key too
  ASSERT_TRUE(w2->Write(testing::MakeConsensus()).ok());
  auto late2 = R<ConsensusPacket>(*t);
  EXPECT_EQ(late2->Take()->size(), 1U);

  auto w3 = W<HeartbeatPacket>(*t);     // state: volatile, a late joiner gets nothing
  ASSERT_TRUE(w3->Write(testing::MakeHeartbeat()).ok());
  auto late3 = R<HeartbeatPacket>(*t);
  EXPECT_TRUE(late3->Take()->empty());
}

TEST(InProcessTransport, RequestedQosMustBeOffered) {
  auto t = Make(4);
  const Qos best_effort{Reliability::kBestEffort, Durability::kVolatile, History::kKeepLast, 1};
  const Qos reliable{Reliability::kReliable, Durability::kVolatile, History::kKeepLast, 1};
  auto w = W<HeartbeatPacket>(*t, WithQos(best_effort));
  auto r = R<HeartbeatPacket>(*t, WithQos(reliable));
  EXPECT_EQ(w->MatchedReaders().value(), 0U);
  EXPECT_EQ(r->MatchedWriters().value(), 0U);
  ASSERT_TRUE(w->Write(testing::MakeHeartbeat()).ok());
  EXPECT_TRUE(r->Take()->empty());
  auto r2 = R<HeartbeatPacket>(*t, WithQos(best_effort));
  EXPECT_EQ(w->MatchedReaders().value(), 1U);
}

TEST(InProcessTransport, DomainsPartitionsAndPrefixesIsolate) {
  auto a = Make(5);
  auto b = Make(6);
  auto c = Make(5, "other");
  TransportOptions po;
  po.domain_id = 5;
  po.topic_prefix = "run2/";
  auto d = std::move(MakeTransport(Vendor::kInProcess, po)).value();
  auto w = W<ClockTickPacket>(*a);
  auto rb = R<ClockTickPacket>(*b);
  auto rc = R<ClockTickPacket>(*c);
  auto rd = R<ClockTickPacket>(*d);
  ASSERT_TRUE(w->Write(testing::MakeClockTick()).ok());
  EXPECT_TRUE(rb->Take()->empty());
  EXPECT_TRUE(rc->Take()->empty());
  EXPECT_TRUE(rd->Take()->empty());
  EXPECT_EQ(w->MatchedReaders().value(), 0U);
}

TEST(InProcessTransport, SameTopicNameWithAnotherTypeIsAnError) {
  auto t = Make(7);
  auto w = W<ClockTickPacket>(*t, WithTopic("x"));
  auto r = t->CreateReader<StepDonePacket>(WithTopic("x"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().source, ToString(Vendor::kInProcess));
  EXPECT_NE(r.error().ToString().find("another type"), std::string::npos);
}

TEST(InProcessTransport, WaitBlocksUntilDataOrTimeout) {
  auto t = Make(8);
  auto w = W<StepDonePacket>(*t);
  auto r = R<StepDonePacket>(*t);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(r->Wait(50ms).value());
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 45ms);

  std::thread writer([&] { ASSERT_TRUE(w->Write(testing::MakeStepDone()).ok()); });
  auto got = r->WaitTake(5s);
  writer.join();
  ASSERT_TRUE(got.ok());
  ASSERT_EQ(got->size(), 1U);
  EXPECT_EQ(Dump((*got)[0]), Dump(testing::MakeStepDone()));
}

TEST(InProcessTransport, WaitForMatchedWakesOnNewEndpoint) {
  auto t = Make(9);
  auto w = W<GroundTruthPacket>(*t);
  std::unique_ptr<Reader<GroundTruthPacket>> r;
  std::thread late([&] { r = R<GroundTruthPacket>(*t); });
  EXPECT_TRUE(w->WaitForReaders(1, 5s).value());
  late.join();
  EXPECT_FALSE(w->WaitForReaders(2, 20ms).value());
}

TEST(ReaderPipeline, RadioRangeDropsFarSendersAndCounts) {
  auto t = Make(10);
  auto w = W<ConsensusPacket>(*t);
  auto r = R<ConsensusPacket>(*t);
  auto range = std::make_shared<RadioRange>(100.0, Vec3(0, 0, 0));
  r->SetRadioRange(range);
  auto near = testing::MakeConsensus(1);
  near.sender_position = Vec3(60, 80, 0);  // exactly 100 m: in range
  auto far = testing::MakeConsensus(2);
  far.sender_position = Vec3(60, 80.1, 0);
  auto unknown = testing::MakeConsensus(3);
  unknown.sender_position = Vec3::Constant(kNaN);
  for (const auto& m : {near, far, unknown}) ASSERT_TRUE(w->Write(m).ok());
  auto got = r->Take().value();
  ASSERT_EQ(got.size(), 1U);
  EXPECT_EQ(got[0].header.sender, 1U);

  range->SetOwnPosition(Vec3(0, 50, 0));  // owner moved: now `far` is in range
  ASSERT_TRUE(w->Write(far).ok());
  EXPECT_EQ(r->Take()->size(), 1U);

  const auto c = r->Counters();
  EXPECT_EQ(c.at(1).accepted, 1U);
  EXPECT_EQ(c.at(2).received, 2U);
  EXPECT_EQ(c.at(2).dropped_range, 1U);
  EXPECT_EQ(c.at(2).accepted, 1U);
  EXPECT_EQ(c.at(3).dropped_range, 1U);
  EXPECT_EQ(r->Total().received, 4U);
}

TEST(ReaderPipeline, FilterPredicateAndValidator) {
  auto t = Make(11);
  auto w = W<ObservationPacket>(*t);
  auto r = R<ObservationPacket>(*t);
  r->SetFilter([](const ObservationPacket& m) { return m.header.sender != 4; });
  r->SetValidator([](const ObservationPacket& m, std::string* why) {
    if (!m.gps_position.allFinite()) {
      *why = "gps not finite";
      return false;
    }
    return true;
  });
  auto bad = testing::MakeObservation(5);  // has a NaN in gps_position
  auto good = bad;
  good.gps_position = Vec3(1, 2, 3);
  auto filtered = good;
  filtered.header.sender = 4;
  for (const auto& m : {bad, good, filtered}) ASSERT_TRUE(w->Write(m).ok());
  auto got = r->Take().value();
  ASSERT_EQ(got.size(), 1U);
  EXPECT_EQ(Dump(got[0]), Dump(good));
  EXPECT_EQ(r->Counters().at(5).rejected, 1U);
  EXPECT_EQ(r->Counters().at(4).dropped_range, 1U);
  EXPECT_EQ(r->LastRejection(), "gps not finite");
}

std::vector<std::uint64_t> LossPattern(std::uint64_t seed, int n) {
  auto t = Make(12);
  auto w = W<StepDonePacket>(*t, WithQos(Qos{Reliability::kReliable, Durability::kVolatile,
                                             History::kKeepAll, 0}));
  auto r = R<StepDonePacket>(*t, WithQos(Qos{Reliability::kReliable, Durability::kVolatile,
                                             History::kKeepAll, 0}));
  r->SetLoss(LossModel<StepDonePacket>{seed, 42, 0.3, {}, {}, 0});
  for (int i = 0; i < n; ++i) {
    auto m = testing::MakeStepDone(1 + static_cast<VehicleId>(i % 2), static_cast<std::uint64_t>(i));
    EXPECT_TRUE(w->Write(m).ok());
  }
  std::vector<std::uint64_t> kept;
  for (const auto& m : r->Take().value()) kept.push_back(m.header.sequence);
  const auto c = r->Counters();
  EXPECT_EQ(c.at(1).received + c.at(2).received, static_cast<std::uint64_t>(n));
  EXPECT_EQ(c.at(1).accepted + c.at(1).dropped_loss, c.at(1).received);
  return kept;
}

TEST(ReaderPipeline, SeededLossIsReproducibleAndNearItsRate) {
  const auto a = LossPattern(7, 2000);
  const auto b = LossPattern(7, 2000);
  const auto c = LossPattern(8, 2000);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_NEAR(static_cast<double>(a.size()) / 2000.0, 0.7, 0.05);
}

TEST(ReaderPipeline, LossDrawsMatchTheCoreStream) {
  // The per-link stream is Rng::Stream(seed, kRadioLoss, {sender, receiver}), one draw per sample.
  auto t = Make(13);
  auto w = W<ClockTickPacket>(*t, WithQos(Qos{Reliability::kReliable, Durability::kVolatile,
                                              History::kKeepAll, 0}));
  auto r = R<ClockTickPacket>(*t, WithQos(Qos{Reliability::kReliable, Durability::kVolatile,
                                              History::kKeepAll, 0}));
  r->SetLoss(LossModel<ClockTickPacket>{99, 3, 0.5, {}, {}, 0});
  Rng expect = Rng::Stream(99, StreamPurpose::kRadioLoss, {protocol::kWorldSender, 3});
  std::vector<bool> expected_kept;
  for (std::uint64_t i = 0; i < 64; ++i) {
    ASSERT_TRUE(w->Write(testing::MakeClockTick(i)).ok());
    expected_kept.push_back(!(expect.Uniform() < 0.5));
  }
  auto got = r->Take().value();
  std::size_t k = 0;
  for (std::uint64_t i = 0; i < 64; ++i) {
    if (expected_kept[i]) {
      ASSERT_LT(k, got.size());
      EXPECT_EQ(got[k++].step, 31 + i);
    }
  }
  EXPECT_EQ(k, got.size());
}

TEST(Transport, VendorNamesAndErrors) {
  EXPECT_EQ(ParseVendor("fastdds"), Vendor::kFastDds);
  EXPECT_EQ(ParseVendor("cyclonedds"), Vendor::kCycloneDds);
  EXPECT_EQ(ParseVendor("inprocess"), Vendor::kInProcess);
  EXPECT_EQ(ParseVendor("opendds"), std::nullopt);
  TransportOptions o;
  o.domain_id = 500;
  auto t = MakeTransport(Vendor::kInProcess, o);
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.error().ToString().find("domain_id"), std::string::npos);
}

// The registry of backends decides what MakeTransport accepts: what each vendor offers, and the
// error for a vendor this build lacks.
TEST(Transport, RegistryOfBackendsSaysWhatEachVendorOffers) {
  const VendorCapabilities inproc = CapabilitiesOf(Vendor::kInProcess);
  EXPECT_TRUE(inproc.available);
  EXPECT_FALSE(inproc.discovery_server);
  EXPECT_FALSE(inproc.security);
  const VendorCapabilities fast = CapabilitiesOf(Vendor::kFastDds);
  const VendorCapabilities cyclone = CapabilitiesOf(Vendor::kCycloneDds);
  EXPECT_EQ(fast.available, VendorAvailable(Vendor::kFastDds));
  EXPECT_EQ(cyclone.available, VendorAvailable(Vendor::kCycloneDds));
  EXPECT_EQ(fast.discovery_server, fast.available);  // Fast DDS has a discovery server
  EXPECT_EQ(fast.security, fast.available);
  EXPECT_FALSE(cyclone.discovery_server);  // Cyclone DDS 0.10 has no discovery-server client
  EXPECT_EQ(cyclone.security, cyclone.available);
  TransportOptions o;
  o.domain_id = 9;
  o.security = SecurityOptions{};
  o.security->writer_partition = "v0";
  o.security->check_files = false;
  auto t = MakeTransport(Vendor::kInProcess, o);
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.error().ToString().find("DDS Security needs a DDS vendor"), std::string::npos) << t.error().ToString();
  if (!VendorAvailable(Vendor::kFastDds)) {  // a build without DDS (the sanitizer stages')
    auto f = MakeTransport(Vendor::kFastDds, TransportOptions{});
    ASSERT_FALSE(f.ok());
    EXPECT_NE(f.error().ToString().find("not available in this build"), std::string::npos) << f.error().ToString();
  }
}

TEST(Transport, CycloneConfigRaisesParticipantLimit) {
  TransportOptions o;
  const std::string xml = CycloneConfigXml(o);
  EXPECT_NE(xml.find("<ParticipantIndex>auto</ParticipantIndex>"), std::string::npos);
  EXPECT_NE(xml.find("<MaxAutoParticipantIndex>100</MaxAutoParticipantIndex>"), std::string::npos);
  EXPECT_NE(xml.find("<Peer Address=\"127.0.0.1\"/>"), std::string::npos);
}

TEST(Transport, CycloneConfigMulticastDiscoveryUsesSpdpOnly) {
  TransportOptions o;
  o.discovery = Discovery::kMulticast;
  const std::string xml = CycloneConfigXml(o);
  EXPECT_NE(xml.find("<AllowMulticast>spdp</AllowMulticast>"), std::string::npos) << xml;
  // No unicast peers or participant index: announcements go to the SPDP multicast group only.
  EXPECT_EQ(xml.find("<Peer "), std::string::npos) << xml;
  EXPECT_EQ(xml.find("ParticipantIndex"), std::string::npos) << xml;
  o.discovery = Discovery::kUnicast;
  EXPECT_NE(CycloneConfigXml(o).find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
}

TEST(Transport, DiscoveryNamesRoundTrip) {
  for (Discovery d : {Discovery::kUnicast, Discovery::kMulticast, Discovery::kServer}) {
    Discovery parsed = d == Discovery::kUnicast ? Discovery::kServer : Discovery::kUnicast;
    ASSERT_TRUE(ParseDiscovery(ToString(d), &parsed)) << ToString(d);
    EXPECT_EQ(parsed, d);
  }
  Discovery untouched = Discovery::kMulticast;
  EXPECT_FALSE(ParseDiscovery("broadcast", &untouched));
  EXPECT_EQ(untouched, Discovery::kMulticast);
}

TEST(Transport, UdpAddressParsingNamesWhatIsWrong) {
  const auto a = ParseUdpAddress("127.0.0.1:11811");
  ASSERT_TRUE(a.ok()) << a.error().ToString();
  EXPECT_EQ(a->host, "127.0.0.1");
  EXPECT_EQ(a->port, 11811);
  for (const char* bad : {"127.0.0.1", ":11811", "127.0.0.1:", "127.0.0.1:0", "127.0.0.1:65536", "127.0.0.1:80x",
                          "localhost:11811", "1.2.3:11811"}) {
    const auto r = ParseUdpAddress(bad);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.error().source, "transport") << bad;
    EXPECT_FALSE(r.error().message.empty()) << bad;
  }
}

TEST(Transport, ServerDiscoveryNeedsAnAddressAndFastDds) {
  TransportOptions o;
  o.domain_id = 9;
  o.discovery = Discovery::kServer;
  o.discovery_server = "127.0.0.1";
  auto t = MakeTransport(Vendor::kFastDds, o);
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.error().ToString().find("discovery server address"), std::string::npos) << t.error().ToString();
  o.discovery_server = "127.0.0.1:11811";
  auto c = MakeTransport(Vendor::kCycloneDds, o);
  ASSERT_FALSE(c.ok());
  // From the registry: Cyclone DDS has no discovery-server client (a build without it: not available).
  const char* why =
      VendorAvailable(Vendor::kCycloneDds) ? "has no discovery-server client" : "not available in this build";
  EXPECT_NE(c.error().ToString().find(why), std::string::npos) << c.error().ToString();
  o.discovery_server = "127.0.0.1:70000";
  auto s = MakeDiscoveryServer(o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().ToString().find("65535"), std::string::npos) << s.error().ToString();
}

}  // namespace
}  // namespace swarmtrack::transport
