// Discovery::kServer: Fast DDS participants that are clients of a swarmtrack discovery server find
// each other through it (and only through it: they have no initial peers), and the server counts
// them. Large Fast DDS swarms run this way (`swarmtrack launch --discovery server`).

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <string>

#include "swarmtrack/transport/transport.h"

namespace swarmtrack::transport {
namespace {

using namespace std::chrono_literals;

TEST(TransportDiscoveryServer, ClientsMatchThroughTheServer) {
  const std::uint16_t port = FreeLoopbackUdpPort();
  ASSERT_NE(port, 0);
  TransportOptions o;
  o.domain_id = 77;
  o.topic_prefix = "ds" + std::to_string(getpid()) + "/";
  o.discovery = Discovery::kServer;
  o.discovery_server = "127.0.0.1:" + std::to_string(port);
  o.peers = {};  // nothing to find by unicast SPDP: the server is the only way
  o.name = "test-discovery-server";
  auto server = MakeDiscoveryServer(o);
  ASSERT_TRUE(server.ok()) << server.error().ToString();
  EXPECT_EQ((*server)->address(), o.discovery_server);

  std::vector<std::unique_ptr<Transport>> clients;
  for (int i = 0; i < 3; ++i) {
    o.name = "client-" + std::to_string(i);
    auto t = MakeTransport(Vendor::kFastDds, o);
    ASSERT_TRUE(t.ok()) << t.error().ToString();
    clients.push_back(std::move(t).value());
  }
  auto w = clients[0]->CreateWriter<ConsensusPacket>();
  auto r1 = clients[1]->CreateReader<ConsensusPacket>();
  auto r2 = clients[2]->CreateReader<ConsensusPacket>();
  ASSERT_TRUE(w.ok() && r1.ok() && r2.ok());
  auto matched = (*w)->WaitForReaders(2, 30s);
  ASSERT_TRUE(matched.ok() && matched.value()) << "the writer did not match both readers through the server";
  ASSERT_TRUE((*r1)->WaitForWriters(1, 30s).value());
  ASSERT_TRUE((*r2)->WaitForWriters(1, 30s).value());
  // A client hears of a peer only after the server registered both.
  EXPECT_GE((*server)->participants(), 2U);

  ConsensusPacket p;
  p.header.sender = 3;
  p.header.sequence = 1;
  p.step = 7;
  p.sender_position = Vec3(1, 2, 3);
  p.mass_size = 1;
  p.mass[0] = 0.5;
  ASSERT_TRUE((*w)->Write(p).ok());
  for (auto* r : {r1->get(), r2->get()}) {
    bool got = false;
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (!got && std::chrono::steady_clock::now() < deadline) {
      auto batch = r->WaitTake(200ms);
      ASSERT_TRUE(batch.ok());
      for (const auto& m : *batch) got = got || (m.header.sender == 3 && m.step == 7);
    }
    EXPECT_TRUE(got) << "a client did not receive the sample";
  }
}

TEST(TransportDiscoveryServer, SecondServerOnATakenPortFails) {
  const std::uint16_t port = FreeLoopbackUdpPort();
  TransportOptions o;
  o.domain_id = 78;
  o.discovery_server = "127.0.0.1:" + std::to_string(port);
  auto first = MakeDiscoveryServer(o);
  ASSERT_TRUE(first.ok()) << first.error().ToString();
  auto second = MakeDiscoveryServer(o);
  EXPECT_FALSE(second.ok()) << "two servers bound " << o.discovery_server;
}

}  // namespace
}  // namespace swarmtrack::transport
