// Cross-vendor interop in two processes: this process (one vendor) writes every message type,
// a swarmtrack_transport_probe (the other vendor) echoes each sample back, and the echo must
// equal the original in every field. Loopback, shared memory off, own domain id per test.

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>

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

void RunInterop(Vendor local, Vendor remote, std::uint32_t domain) {
  const std::string prefix = "it" + std::to_string(getpid()) + "/";
  Child probe({SWARMTRACK_PROBE_PATH, "echo", "--vendor", ToString(remote), "--domain",
               std::to_string(domain), "--prefix", prefix, "--timeout-s", "120"});
  ASSERT_TRUE(probe.started());
  ASSERT_EQ(probe.ReadLine(30s), "READY");

  TransportOptions o;
  o.domain_id = domain;
  o.topic_prefix = prefix;
  o.shared_memory = false;
  auto t = MakeTransport(local, o);
  ASSERT_TRUE(t.ok()) << t.error().ToString();
  ExpectEcho(**t, testing::MakeVehicleState());
  ExpectEcho(**t, testing::MakeGroundTruth());
  ExpectEcho(**t, testing::MakeObservation());
  ExpectEcho(**t, testing::MakeConsensus());
  ExpectEcho(**t, testing::MakeTargetEstimate());
  ExpectEcho(**t, testing::MakeSetpoint());
  ExpectEcho(**t, testing::MakeHeartbeat());
  ExpectEcho(**t, testing::MakeClockTick());
  ExpectEcho(**t, testing::MakeStepDone());
  EXPECT_EQ(probe.Terminate(), 0);
}

TEST(TransportInterop, FastDdsWritesCycloneEchoes) { RunInterop(Vendor::kFastDds, Vendor::kCycloneDds, 71); }
TEST(TransportInterop, CycloneWritesFastDdsEchoes) { RunInterop(Vendor::kCycloneDds, Vendor::kFastDds, 72); }

}  // namespace
}  // namespace swarmtrack::transport
