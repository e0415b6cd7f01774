// The lockstep start-up handshake of service::Participant, in process: a process announces
// "ready" only after it heard the world's standby tick, never because some other writer of the
// clock topic (a tool, a hostile participant) made its matched-writer count look complete. And the
// services' reader QoS of per-step data: another writer's burst of one key keeps the genuine sample.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <optional>
#include <thread>

#include "swarmtrack/service/service.h"
#include "swarmtrack/transport/transport.h"

namespace swarmtrack::service {
namespace {

using namespace std::chrono_literals;
using transport::ClockTickPacket;
using transport::ProcessKind;
using transport::StepDonePacket;

std::unique_ptr<transport::Transport> Make(const std::string& name) {
  transport::TransportOptions o;
  o.domain_id = 41;
  o.name = name;
  auto t = transport::MakeTransport(transport::Vendor::kInProcess, o);
  EXPECT_TRUE(t.ok());
  return std::move(t).value();
}

ClockTickPacket Tick(std::uint32_t sender, std::uint64_t step, bool stop = false) {
  ClockTickPacket t;
  t.header.sender = sender;
  t.header.sequence = step + 1;
  t.step = step;
  t.step_period_ns = 50'000'000;
  t.stop = stop;
  return t;
}

/// Takes StepDone samples for up to `within`; returns the first with `step`, if any.
std::optional<StepDonePacket> AwaitDone(transport::Reader<StepDonePacket>& r, std::uint64_t step,
                                        std::chrono::milliseconds within) {
  const auto until = std::chrono::steady_clock::now() + within;
  while (std::chrono::steady_clock::now() < until) {
    auto got = r.WaitTake(20ms);
    if (!got.ok()) return std::nullopt;
    for (const auto& d : got.value()) {
      if (d.step == step) return d;
    }
  }
  return std::nullopt;
}

TEST(Participant, ReadyOnlyAfterTheWorldsStandbyTick) {
  auto process = Make("estimator-3");
  auto decoy = Make("decoy");
  auto world = Make("world");
  auto decoy_clock = decoy->CreateWriter<ClockTickPacket>().value();

  Participant p(*process, {3, ProcessKind::kEstimator});
  ASSERT_TRUE(p.ok()) << p.error();
  // The decoy alone completes the match counts the process checks before start-up ...
  const MatchCheck clock_writers = p.Checks().front();
  ASSERT_EQ(clock_writers.what, "clock writers");
  ASSERT_TRUE(WaitMatched("participant-test", {clock_writers}, service::Now() + 1s));
  auto done = world->CreateReader<StepDonePacket>(
                       {.topic = StepDoneTopic(ProcessKind::kEstimator), .qos = DeepReaderQos(transport::QosClass::kClock)})
                  .value();

  std::optional<ClockTickPacket> first;
  std::thread loop([&] { first = p.NextTick(); });
  // ... and it ticks, impersonating nobody: a tick not from the world is no reason to be ready.
  ASSERT_TRUE(decoy_clock->Write(Tick(7, kStandbyStep)).ok());
  ASSERT_TRUE(decoy_clock->Write(Tick(7, 0)).ok());
  EXPECT_FALSE(AwaitDone(*done, kReadyStep, 400ms).has_value()) << "ready before the world was heard";

  auto world_clock = world->CreateWriter<ClockTickPacket>().value();
  ASSERT_TRUE(world_clock->Write(Tick(protocol::kWorldSender, kStandbyStep)).ok());
  const auto ready = AwaitDone(*done, kReadyStep, 5000ms);
  ASSERT_TRUE(ready.has_value()) << "no ready after the standby tick";
  EXPECT_EQ(ready->vehicle, 3U);
  EXPECT_EQ(ready->process, ProcessKind::kEstimator);

  ASSERT_TRUE(world_clock->Write(Tick(protocol::kWorldSender, 0)).ok());
  loop.join();
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->step, 0U) << "the standby tick is not a step";
}

TEST(Participant, LateJoinerGetsTheStandbyTickFromHistory) {
  // Transient-local: the world wrote standby before this process existed.
  auto world = Make("world");
  auto world_clock = world->CreateWriter<ClockTickPacket>().value();
  ASSERT_TRUE(world_clock->Write(Tick(protocol::kWorldSender, kStandbyStep)).ok());
  auto done = world->CreateReader<StepDonePacket>(
                       {.topic = StepDoneTopic(ProcessKind::kSensing), .qos = DeepReaderQos(transport::QosClass::kClock)})
                  .value();

  auto process = Make("sensing-1");
  Participant p(*process, {1, ProcessKind::kSensing});
  ASSERT_TRUE(p.ok()) << p.error();
  std::optional<ClockTickPacket> first;
  std::thread loop([&] { first = p.NextTick(); });
  ASSERT_TRUE(AwaitDone(*done, kReadyStep, 5000ms).has_value());
  ASSERT_TRUE(world_clock->Write(Tick(protocol::kWorldSender, 0, /*stop=*/true)).ok());
  loop.join();
  EXPECT_FALSE(first.has_value()) << "a stop tick ends the loop";
  EXPECT_TRUE(AwaitDone(*done, kStopAckStep, 5000ms).has_value());
}

TEST(Endpoints, NameTheEndpointAndTheTransportsErrorOfTheFirstFailure) {
  transport::TransportOptions o;
  o.domain_id = 42;
  o.name = "endpoints";
  o.topic_prefix = "run7/";
  auto made = transport::MakeTransport(transport::Vendor::kInProcess, o);
  ASSERT_TRUE(made.ok()) << made.error().ToString();
  auto& t = *made.value();
  Endpoints endpoints(t);
  auto clock = endpoints.Writer<ClockTickPacket>({.topic = std::string("shared"), .qos = std::nullopt});
  ASSERT_NE(clock, nullptr);
  EXPECT_TRUE(endpoints.ok()) << endpoints.error();
  // The in-process bus refuses a second type on a topic: the reader fails, then a writer too.
  auto done = endpoints.Reader<StepDonePacket>({.topic = std::string("shared"), .qos = std::nullopt});
  auto done_w = endpoints.Writer<StepDonePacket>({.topic = std::string("shared"), .qos = std::nullopt});
  EXPECT_EQ(done, nullptr);
  EXPECT_EQ(done_w, nullptr);
  EXPECT_FALSE(endpoints.ok());
  const std::string why = endpoints.error();
  EXPECT_EQ(why.rfind("cannot create the reader of run7/shared: ", 0), 0U) << why;
  EXPECT_NE(why.find("topic exists with another type"), std::string::npos) << why;
}

// A service whose teardown hangs (a vendor's participant deletion) still ends, with its status and a
// line that says so, once its work is done.
TEST(BoundTeardown, AHangingTeardownEndsWithTheRunsStatus) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // a fresh child: the watchdog starts a thread after fork
  EXPECT_EXIT(
      {
        BoundTeardown("swarmtrack-test", 3, std::chrono::seconds(1));
        for (;;) ::pause();  // a teardown that never returns
      },
      ::testing::ExitedWithCode(3), "swarmtrack-test: teardown .* did not end within 1 s: exiting with status 3");
}

/// Takes what `r` holds and says whether the sample of `sender` at `step` with `sequence` is among it.
bool Holds(transport::Reader<protocol::VehicleStatePacket>& r, VehicleId sender, std::uint64_t step,
           std::uint64_t sequence) {
  auto got = r.Take();
  if (!got.ok()) return false;
  return std::any_of(got.value().begin(), got.value().end(), [&](const protocol::VehicleStatePacket& p) {
    return p.header.sender == sender && p.step == step && p.header.sequence == sequence;
  });
}

// A writer that matches a reader late delivers its whole transient-local history of a key at once
// (up to its depth, LockstepDataQos's 32): with a reader of that depth the burst pushed the step's
// genuine sample out before it was taken (services_fault_HostileWriter, ~1 run in 15 on a loaded host).
TEST(StepDataReaderQos, AnotherWritersWholeHistoryOfAKeyKeepsTheGenuineSample) {
  auto sensing = Make("sensing-1");
  auto hostile = Make("hostile");
  auto control = Make("control-1");
  const transport::EndpointOptions class_depth{.topic = "step_data_qos_test", .qos = LockstepDataQos()};
  const transport::EndpointOptions deep{.topic = "step_data_qos_test", .qos = StepDataReaderQos()};
  auto reader = control->CreateReader<protocol::VehicleStatePacket>(deep).value();
  auto shallow = control->CreateReader<protocol::VehicleStatePacket>(class_depth).value();
  auto genuine = sensing->CreateWriter<protocol::VehicleStatePacket>(class_depth).value();
  auto burst = hostile->CreateWriter<protocol::VehicleStatePacket>(class_depth).value();
  protocol::VehicleStatePacket p;
  p.header.sender = 1;
  p.header.sequence = 8;
  p.step = 7;
  ASSERT_TRUE(genuine->Write(p).ok());
  for (std::int32_t i = 0; i < LockstepDataQos().depth; ++i) {  // copies of older steps, as replayed
    p.header.sequence = 1000 + static_cast<std::uint64_t>(i);
    p.step = static_cast<std::uint64_t>(i % 7);
    ASSERT_TRUE(burst->Write(p).ok());
  }
  EXPECT_TRUE(Holds(*reader, 1, 7, 8));
  EXPECT_FALSE(Holds(*shallow, 1, 7, 8)) << "the class depth kept it: the burst no longer tests the depth";
  EXPECT_GT(StepDataReaderQos().depth, 2 * LockstepDataQos().depth);
}

}  // namespace
}  // namespace swarmtrack::service
