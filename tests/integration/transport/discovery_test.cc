// 12+ participants on one host, each its own process, discover each other without any user
// configuration, on each vendor and mixed (loopback has no multicast here: both vendors need the
// unicast settings the transport applies by itself).

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>

#include "swarmtrack/test_support/support.h"
#include "swarmtrack/transport/transport.h"

namespace swarmtrack::transport {
namespace {

using namespace std::chrono_literals;
using swarmtrack::test::Child;

constexpr int kParticipants = 12;

void RunDiscovery(const std::vector<Vendor>& vendors, std::uint32_t domain) {
  const std::string prefix = "disc" + std::to_string(getpid()) + "/";
  std::vector<Child> children;
  for (Vendor v : vendors) {
    children.emplace_back(std::vector<std::string>{
        SWARMTRACK_PROBE_PATH, "discover", "--vendor", ToString(v), "--domain",
        std::to_string(domain), "--prefix", prefix, "--expect", std::to_string(vendors.size()),
        "--timeout-s", "30"});
    ASSERT_TRUE(children.back().started());
  }
  double worst_ms = 0;
  for (std::size_t i = 0; i < children.size(); ++i) {
    const std::string line = children[i].ReadLine(45s);
    ASSERT_EQ(line.rfind("DISCOVERED ", 0), 0U) << "participant " << i << " (" << ToString(vendors[i])
                                                << "): '" << line << "'";
    worst_ms = std::max(worst_ms, std::stod(line.substr(11)));
  }
  for (auto& c : children) EXPECT_EQ(c.Terminate(), 0);
  std::printf("%zu participants: all discovered all within %.0f ms (slowest process)\n",
              vendors.size(), worst_ms);
}

TEST(TransportDiscovery, TwelveFastDdsProcesses) {
  RunDiscovery(std::vector<Vendor>(kParticipants, Vendor::kFastDds), 73);
}
TEST(TransportDiscovery, TwelveCycloneProcesses) {
  RunDiscovery(std::vector<Vendor>(kParticipants, Vendor::kCycloneDds), 74);
}
TEST(TransportDiscovery, TwelveMixedProcesses) {
  std::vector<Vendor> v;
  for (int i = 0; i < kParticipants; ++i) v.push_back(i % 2 == 0 ? Vendor::kFastDds : Vendor::kCycloneDds);
  RunDiscovery(v, 75);
}

}  // namespace
}  // namespace swarmtrack::transport
