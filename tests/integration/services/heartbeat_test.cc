// service::Heartbeat over the in-process transport: what a beat carries (state, last step, the sums
// of the counters of the endpoints it was given) and when beats go out (one at Start, one per
// period, a last one with state "stopping" at Stop). And over DDS: every service binary that does
// not run the bearing-only lockstep (the chameleon and videography services) beats too.

#include "swarmtrack/service/heartbeat.h"

#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "swarmtrack/protocol/videography_packets.h"
#include "swarmtrack/test_support/support.h"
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

// Each service alone (its peers never come: it waits in discovery, beating) on one Cyclone DDS
// domain; a monitor must hear a beat from every one of them, with its (vehicle, process) key.
TEST(Heartbeat, ChameleonAndVideographyServicesBeat) {
  const std::string bin = test::BinDir();
  const std::string src = test::SourceDir();
  ASSERT_FALSE(bin.empty() || src.empty()) << "SWARMTRACK_BIN_DIR / SWARMTRACK_SOURCE_DIR unset";
  constexpr int kDomain = 201;
  transport::TransportOptions o;
  o.domain_id = kDomain;
  o.name = "heartbeat-monitor";
  auto monitor = transport::MakeTransport(transport::Vendor::kCycloneDds, o);
  ASSERT_TRUE(monitor.ok()) << monitor.error().ToString();
  auto beats = monitor.value()->CreateReader<HeartbeatPacket>();
  ASSERT_TRUE(beats.ok()) << beats.error().ToString();

  const std::string chameleon = src + "/scenarios/chameleon/experiment1.toml";
  const std::string videography = src + "/scenarios/videography/overlap-team.toml";
  const std::vector<std::string> dds{"--dds", "cyclonedds", "--domain", std::to_string(kDomain), "--discovery-timeout",
                                     "60"};
  struct Service {
    std::string binary;
    std::vector<std::string> args;
    std::pair<std::uint32_t, ProcessKind> key;
  };
  // Chameleon sensing of vehicle 7 and control of vehicle 8 (not the videography drone 0 of the
  // same process kinds): neither has its partner, so both stay in discovery, beating, instead of
  // flying the scenario in a second (a best-effort beat sent before the monitor matched is lost).
  // Likewise the videography drone 0 and its sensing wait for the scenario's other drones.
  const std::vector<Service> services{
      {"swarmtrack-chameleon-sensing", {"--vehicle", "7", "--scenario", chameleon}, {7, ProcessKind::kSensing}},
      {"swarmtrack-chameleon-control", {"--vehicle", "8", "--scenario", chameleon}, {8, ProcessKind::kControl}},
      {"swarmtrack-videography-world", {"--scenario", videography}, {protocol::kWorldSender, ProcessKind::kWorld}},
      {"swarmtrack-videography-planner", {"--scenario", videography}, {protocol::kPlannerSender, ProcessKind::kTool}},
      {"swarmtrack-videography-sensing", {"--vehicle", "0", "--scenario", videography}, {0, ProcessKind::kSensing}},
      {"swarmtrack-videography-drone", {"--vehicle", "0", "--scenario", videography}, {0, ProcessKind::kControl}},
  };
  const std::string dir = test::MakeTempDir("service-heartbeats");
  ASSERT_FALSE(dir.empty());
  std::map<std::pair<std::uint32_t, ProcessKind>, std::string> missing;
  std::vector<pid_t> pids;
  for (const Service& s : services) {
    std::vector<std::string> argv{bin + "/" + s.binary};
    argv.insert(argv.end(), s.args.begin(), s.args.end());
    argv.insert(argv.end(), dds.begin(), dds.end());
    const pid_t pid = test::SpawnTiedToTest(argv, dir + "/" + s.binary + ".log");
    ASSERT_GT(pid, 0) << s.binary;
    pids.push_back(pid);
    missing[s.key] = s.binary;
  }
  // Beats come about once a second from each; the planner's first after its ILP solve.
  const auto until = std::chrono::steady_clock::now() + 60s;
  while (!missing.empty() && std::chrono::steady_clock::now() < until) {
    auto got = beats.value()->WaitTake(200ms);
    ASSERT_TRUE(got.ok()) << got.error().ToString();
    for (const HeartbeatPacket& b : got.value()) {
      EXPECT_EQ(b.header.sender, b.vehicle);
      EXPECT_LE(static_cast<int>(b.state), static_cast<int>(ProcessState::kStopping));
      missing.erase({b.vehicle, b.process});
    }
  }
  for (const pid_t pid : pids) ::kill(pid, SIGTERM);
  for (std::size_t i = 0; i < pids.size(); ++i) {
    const int rc = test::WaitExit(pids[i]);
    EXPECT_TRUE(rc == 0 || rc == 128 + SIGTERM)
        << services[i].binary << " exited " << rc << ": " << test::ReadFile(dir + "/" + services[i].binary + ".log");
  }
  for (const auto& [key, binary] : missing) {
    ADD_FAILURE() << binary << " (vehicle " << key.first << ", process " << static_cast<int>(key.second)
                  << ") sent no heartbeat within 60 s: " << test::ReadFile(dir + "/" + binary + ".log");
  }
}

}  // namespace
}  // namespace swarmtrack::service
