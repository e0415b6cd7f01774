// service::Heartbeat over the in-process transport: what a beat carries (state, last step, the sums
// of the counters of the endpoints it was given) and when beats go out (one at Start, one per
// period, a last one with state "stopping" at Stop).

#include "swarmtrack/service/heartbeat.h"

#include <gtest/gtest.h>

#include <chrono>
#include <optional>

#include "swarmtrack/transport/transport.h"

namespace swarmtrack::service {
namespace {

using namespace std::chrono_literals;
using transport::HeartbeatPacket;
using transport::ProcessKind;
using transport::ProcessState;

std::unique_ptr<transport::Transport> Make(const std::string& name) {
  transport::TransportOptions o;
  o.domain_id = 28;
  o.name = name;
  auto t = transport::MakeTransport(transport::Vendor::kInProcess, o);
  EXPECT_TRUE(t.ok());
  return std::move(t).value();
}

/// The next beat within `within` (event-driven: blocks on the reader).
std::optional<HeartbeatPacket> NextBeat(transport::Reader<HeartbeatPacket>& r, std::chrono::milliseconds within) {
  const auto until = std::chrono::steady_clock::now() + within;
  while (std::chrono::steady_clock::now() < until) {
    auto got = r.WaitTake(20ms);
    if (got.ok() && !got.value().empty()) return got.value().back();
  }
  return std::nullopt;
}

TEST(Heartbeat, CarriesStateLastStepAndCounterSums) {
  auto t = Make("sensing-2");
  auto monitor = Make("monitor");
  auto beats = monitor->CreateReader<HeartbeatPacket>().value();
  // Endpoints of the "process": one writer, one reader fed by another participant.
  auto obs_w = t->CreateWriter<transport::ObservationPacket>().value();
  auto consensus_r = t->CreateReader<transport::ConsensusPacket>().value();
  auto consensus_w = monitor->CreateWriter<transport::ConsensusPacket>().value();

  Heartbeat hb(*t, {2, ProcessKind::kSensing}, 50ms);
  ASSERT_TRUE(hb.ok()) << hb.error();
  hb.Count(*obs_w);
  hb.Count(*consensus_r);
  const HeartbeatPacket before = hb.Make();
  EXPECT_EQ(before.vehicle, 2U);
  EXPECT_EQ(before.header.sender, 2U);
  EXPECT_EQ(before.process, ProcessKind::kSensing);
  EXPECT_EQ(before.state, ProcessState::kStarting);
  EXPECT_EQ(before.last_step, HeartbeatPacket::kNoStep);
  EXPECT_EQ(before.messages_sent, 0U);
  EXPECT_EQ(before.messages_received, 0U);

  transport::ObservationPacket o;
  o.header.sender = 2;
  ASSERT_TRUE(obs_w->Write(o).ok());
  ASSERT_TRUE(obs_w->Write(o).ok());
  transport::ConsensusPacket c;
  c.header.sender = 1;
  ASSERT_TRUE(consensus_w->Write(c).ok());
  auto got = consensus_r->WaitTake(2s);
  ASSERT_TRUE(got.ok());
  ASSERT_EQ(got.value().size(), 1U);

  hb.Start();
  auto first = NextBeat(*beats, 2000ms);
  ASSERT_TRUE(first.has_value()) << "no beat at Start";
  EXPECT_EQ(first->state, ProcessState::kStarting);
  EXPECT_EQ(first->messages_sent, 2U) << "the two observations (the beat itself is counted once written)";
  EXPECT_EQ(first->messages_received, 1U);
  EXPECT_EQ(first->header.sequence, 1U);

  hb.SetState(ProcessState::kRunning);
  hb.SetLastStep(7);
  hb.SetLastStep(kStopAckStep);  // the stop acknowledgement is no step
  auto periodic = NextBeat(*beats, 5000ms);
  ASSERT_TRUE(periodic.has_value()) << "no beat within 100 periods";
  EXPECT_EQ(periodic->state, ProcessState::kRunning);
  EXPECT_EQ(periodic->last_step, 7U);
  EXPECT_GE(periodic->messages_sent, 3U) << "the first beat counts from the second on";
  EXPECT_GT(periodic->uptime_ns, first->uptime_ns);
  EXPECT_GT(periodic->header.sequence, first->header.sequence);

  hb.Stop();
  std::optional<HeartbeatPacket> last;
  while (auto b = NextBeat(*beats, 200ms)) last = b;  // drains beats of periods that ended meanwhile
  ASSERT_TRUE(last.has_value()) << "no beat at Stop";
  EXPECT_EQ(last->state, ProcessState::kStopping);
  hb.Stop();  // idempotent: no further beat
  EXPECT_FALSE(NextBeat(*beats, 100ms).has_value());
}

}  // namespace
}  // namespace swarmtrack::service
