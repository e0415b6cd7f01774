// Cross-vendor interop in two processes: this process (one vendor) writes every message type,
// a swarmtrack_transport_probe (the other vendor) echoes each sample back, and the echo must
// equal the original in every field. Loopback, shared memory off, own domain id per test. And,
// with the same echo as the reader, a writer's wait for acknowledgments on each vendor.

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "../../unit/transport/samples.h"
#include "swarmtrack/test_support/support.h"
#include "swarmtrack/transport/transport.h"

namespace swarmtrack::transport {
namespace {

using namespace std::chrono_literals;
using swarmtrack::test::Child;
using testing::Dump;

template <typename T>
void ExpectEcho(Transport& t, const T& sample) {
  SCOPED_TRACE(ToString(MessageTraits<T>::kKind));
  EndpointOptions req;
  req.topic = "req/" + std::string(MessageTraits<T>::kTopic);
  EndpointOptions rep;
  rep.topic = "rep/" + std::string(MessageTraits<T>::kTopic);
  auto w = t.CreateWriter<T>(req);
  auto r = t.CreateReader<T>(rep);
  ASSERT_TRUE(w.ok()) << w.error().ToString();
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  ASSERT_TRUE((*w)->WaitForReaders(1, 20s).value()) << "remote reader not discovered";
  ASSERT_TRUE((*r)->WaitForWriters(1, 20s).value()) << "remote writer not discovered";
  // Best-effort topics may lose a sample, and the echo's writer may match our reader a little
  // later than we matched its reader: resend until the echo arrives (waits, no sleeps).
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  std::vector<T> got;
  while (got.empty() && std::chrono::steady_clock::now() < deadline) {
    ASSERT_TRUE((*w)->Write(sample).ok());
    auto batch = (*r)->WaitTake(200ms);
    ASSERT_TRUE(batch.ok()) << batch.error().ToString();
    got = std::move(batch).value();
  }
  ASSERT_FALSE(got.empty()) << "no echo";
  for (const auto& g : got) EXPECT_EQ(Dump(g), Dump(sample));
  EXPECT_EQ((*r)->Total().rejected, 0U);
}

/// The probe (vendor `remote`) echoing every type under `prefix` ("<prefix>req/<topic>" back on
/// "<prefix>rep/<topic>"), and this process's side (`local`: loopback, shared memory off).
struct Echo {
  std::optional<Child> probe;
  std::unique_ptr<Transport> transport;
};
void StartEcho(Vendor local, Vendor remote, std::uint32_t domain, const std::string& prefix, Echo* out) {
  out->probe.emplace(std::vector<std::string>{SWARMTRACK_PROBE_PATH, "echo", "--vendor", ToString(remote), "--domain",
                                              std::to_string(domain), "--prefix", prefix, "--timeout-s", "120"});
  ASSERT_TRUE(out->probe->started());
  ASSERT_EQ(out->probe->ReadLine(30s), "READY");
  TransportOptions o;
  o.domain_id = domain;
  o.topic_prefix = prefix;
  o.shared_memory = false;
  auto t = MakeTransport(local, o);
  ASSERT_TRUE(t.ok()) << t.error().ToString();
  out->transport = std::move(t).value();
}

void RunInterop(Vendor local, Vendor remote, std::uint32_t domain) {
  Echo e;
  ASSERT_NO_FATAL_FAILURE(StartEcho(local, remote, domain, "it" + std::to_string(getpid()) + "/", &e));
  Child& probe = *e.probe;
  Transport& t = *e.transport;
  ExpectEcho(t, testing::MakeVehicleState());
  ExpectEcho(t, testing::MakeGroundTruth());
  ExpectEcho(t, testing::MakeObservation());
  ExpectEcho(t, testing::MakeConsensus());
  ExpectEcho(t, testing::MakeTargetEstimate());
  ExpectEcho(t, testing::MakeSetpoint());
  ExpectEcho(t, testing::MakeHeartbeat());
  ExpectEcho(t, testing::MakeClockTick());
  ExpectEcho(t, testing::MakeStepDone());
  EXPECT_EQ(probe.Terminate(), 0);
}

// A writer's wait for acknowledgments (the sensing's at exit, service::AwaitAcknowledged: states
// still in repair die with their writer) holds while a matched reader has not acknowledged: the
// reader's process (the echo) is stopped (SIGSTOP), so the wait times out (false); once it runs
// again the wait returns true and every sample comes back. A wait that does not wait fails the
// first check.
void ExpectAcknowledgmentWait(Vendor vendor, std::uint32_t domain) {
  Echo e;
  ASSERT_NO_FATAL_FAILURE(StartEcho(vendor, vendor, domain, "ack" + std::to_string(getpid()) + "/", &e));
  Child& probe = *e.probe;
  Transport& t = *e.transport;
  const std::string topic(MessageTraits<ConsensusPacket>::kTopic);
  auto w = t.CreateWriter<ConsensusPacket>({.topic = "req/" + topic, .qos = std::nullopt});
  auto r = t.CreateReader<ConsensusPacket>({.topic = "rep/" + topic, .qos = std::nullopt});
  ASSERT_TRUE(w.ok() && r.ok());
  ASSERT_TRUE((*w)->WaitForReaders(1, 20s).value()) << "the echo's reader not discovered";
  ASSERT_TRUE((*r)->WaitForWriters(1, 20s).value()) << "the echo's writer not discovered";
  ASSERT_TRUE(probe.Signal(SIGSTOP));
  constexpr VehicleId kSamples = 20;  // one per instance (the class keeps 32 per instance)
  for (VehicleId v = 0; v < kSamples; ++v) {
    ConsensusPacket p = testing::MakeConsensus();
    p.header.sender = v;
    ASSERT_TRUE((*w)->Write(p).ok());
  }
  const auto while_stopped = (*w)->WaitForAcknowledgments(1s);
  ASSERT_TRUE(probe.Signal(SIGCONT));
  const auto after = (*w)->WaitForAcknowledgments(10s);
  ASSERT_TRUE(while_stopped.ok()) << while_stopped.error().ToString();
  EXPECT_FALSE(while_stopped.value()) << "acknowledged by a reader whose process was stopped";
  ASSERT_TRUE(after.ok()) << after.error().ToString();
  EXPECT_TRUE(after.value()) << "not acknowledged within 10 s of the reader running again";
  std::set<VehicleId> echoed;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (echoed.size() < kSamples && std::chrono::steady_clock::now() < deadline) {
    auto got = (*r)->WaitTake(100ms);
    ASSERT_TRUE(got.ok()) << got.error().ToString();
    for (const auto& p : got.value()) echoed.insert(p.header.sender);
  }
  EXPECT_EQ(echoed.size(), kSamples) << "not every acknowledged sample reached the reader";
  EXPECT_EQ(probe.Terminate(), 0);
}

TEST(TransportAcknowledgments, FastDdsWaitHoldsForAStoppedReader) { ExpectAcknowledgmentWait(Vendor::kFastDds, 93); }
TEST(TransportAcknowledgments, CycloneWaitHoldsForAStoppedReader) { ExpectAcknowledgmentWait(Vendor::kCycloneDds, 94); }

TEST(TransportInterop, FastDdsWritesCycloneEchoes) { RunInterop(Vendor::kFastDds, Vendor::kCycloneDds, 71); }
TEST(TransportInterop, CycloneWritesFastDdsEchoes) { RunInterop(Vendor::kCycloneDds, Vendor::kFastDds, 72); }

}  // namespace
}  // namespace swarmtrack::transport
