// Discovery::kMulticast: a Fast DDS and a Cyclone DDS participant with no unicast peers at all find
// each other by SPDP multicast and exchange data both ways. Runs in a network namespace of its own
// (unshare(CLONE_NEWNET), root) whose loopback gets the MULTICAST flag, so the host's `lo` is never
// touched; skipped, saying why, where that is not allowed.

#include <gtest/gtest.h>
#include <net/if.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <string>

#include "swarmtrack/transport/transport.h"

namespace swarmtrack::transport {
namespace {

using namespace std::chrono_literals;

/// Enters a new network namespace and brings its `lo` up with MULTICAST; "" or why not.
std::string EnterNamespaceWithMulticastLoopback() {
  if (unshare(CLONE_NEWNET) != 0) return std::string("unshare(CLONE_NEWNET): ") + std::strerror(errno);
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return "socket failed";
  ifreq req{};
  std::strncpy(req.ifr_name, "lo", IFNAMSIZ - 1);
  std::string why;
  if (ioctl(fd, SIOCGIFFLAGS, &req) != 0) {
    why = "SIOCGIFFLAGS lo failed";
  } else {
    req.ifr_flags = static_cast<short>(req.ifr_flags | IFF_UP | IFF_MULTICAST);
    if (ioctl(fd, SIOCSIFFLAGS, &req) != 0) why = std::string("SIOCSIFFLAGS lo: ") + std::strerror(errno);
  }
  close(fd);
  return why;
}

template <typename T>
bool Receives(Reader<T>& r, std::uint64_t step) {
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (std::chrono::steady_clock::now() < deadline) {
    auto batch = r.WaitTake(200ms);
    if (!batch.ok()) return false;
    for (const auto& m : *batch) {
      if (m.step == step) return true;
    }
  }
  return false;
}

TEST(TransportMulticastDiscovery, FastDdsAndCycloneMeetWithoutPeers) {
  // Before anything creates a DDS thread: threads inherit the namespace of their creator.
  if (const std::string why = EnterNamespaceWithMulticastLoopback(); !why.empty()) {
    GTEST_SKIP() << "needs a network namespace of its own (root): " << why;
  }
  ASSERT_TRUE(LoopbackHasMulticast());
  TransportOptions o;
  o.domain_id = 79;
  o.topic_prefix = "mc/";
  o.discovery = Discovery::kMulticast;
  o.peers = {};  // unicast SPDP has nowhere to go: only multicast can make them meet
  o.name = "fast";
  auto fast = MakeTransport(Vendor::kFastDds, o);
  o.name = "cyclone";
  auto cyclone = MakeTransport(Vendor::kCycloneDds, o);
  ASSERT_TRUE(fast.ok()) << fast.error().ToString();
  ASSERT_TRUE(cyclone.ok()) << cyclone.error().ToString();
  auto fw = (*fast)->CreateWriter<ConsensusPacket>();
  auto cr = (*cyclone)->CreateReader<ConsensusPacket>();
  auto cw = (*cyclone)->CreateWriter<TargetEstimatePacket>();
  auto fr = (*fast)->CreateReader<TargetEstimatePacket>();
  ASSERT_TRUE(fw.ok() && cr.ok() && cw.ok() && fr.ok());
  ASSERT_TRUE((*fw)->WaitForReaders(1, 30s).value()) << "Fast DDS writer never matched the Cyclone reader";
  ASSERT_TRUE((*cw)->WaitForReaders(1, 30s).value()) << "Cyclone writer never matched the Fast DDS reader";
  ASSERT_TRUE((*cr)->WaitForWriters(1, 30s).value());
  ASSERT_TRUE((*fr)->WaitForWriters(1, 30s).value());

  ConsensusPacket c;
  c.header.sender = 1;
  c.header.sequence = 1;
  c.step = 11;
  c.sender_position = Vec3(0, 0, 10);
  c.mass_size = 1;
  c.mass[0] = 1.0;
  ASSERT_TRUE((*fw)->Write(c).ok());
  EXPECT_TRUE(Receives(**cr, 11)) << "Fast DDS -> Cyclone";

  TargetEstimatePacket e;
  e.header.sender = 2;
  e.header.sequence = 1;
  e.step = 12;
  e.valid = false;
  ASSERT_TRUE((*cw)->Write(e).ok());
  EXPECT_TRUE(Receives(**fr, 12)) << "Cyclone -> Fast DDS";
}

}  // namespace
}  // namespace swarmtrack::transport
