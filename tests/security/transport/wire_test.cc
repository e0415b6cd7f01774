// What the wire shows (ctest labels security, network; needs root for the namespaces): two
// participants in two network namespaces joined by a veth pair, DDS on real UDP between them, and
// a packet capture on the receiver's side of the link. The sender writes consensus packets whose
// mass entries all hold kWireMarker. Without security the marker's bytes are in the capture (the
// control: the check can find it); with DDS Security (governance: data and metadata encrypted)
// they are not, while the receiver demonstrably got the same 20 packets through that link.
// Every vendor pair. Without CAP_NET_ADMIN every case is reported as skipped.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "../../unit/transport/samples.h"
#include "swarmtrack/test_support/support.h"
#include "swarmtrack/transport/transport.h"

namespace swarmtrack::transport {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
using swarmtrack::test::Child;
using swarmtrack::test::RunCommand;

/// Two namespaces A (10.98.0.1) and B (10.98.0.2) and a veth pair between them, removed on exit.
/// Names carry the pid so parallel test processes do not meet.
class Link {
 public:
  Link() {
    const std::string p = std::to_string(getpid());
    a_ = "stwa" + p;
    b_ = "stwb" + p;
    const std::string script =
        "set -e; ip netns add " + a_ + "; ip netns add " + b_ + "; ip link add " + a_ + " type veth peer name " + b_ +
        "; ip link set " + a_ + " netns " + a_ + "; ip link set " + b_ + " netns " + b_ + "; ip -n " + a_ +
        " addr add 10.98.0.1/24 dev " + a_ + "; ip -n " + b_ + " addr add 10.98.0.2/24 dev " + b_ + "; for n in " + a_ +
        " " + b_ + "; do ip -n $n link set lo up; ip -n $n link set $n up; done";
    const auto r = RunCommand(script + " 2>&1");
    ok_ = r.status == 0;
    why_ = r.output;
  }
  ~Link() { (void)RunCommand("ip netns del " + a_ + " 2>/dev/null; ip netns del " + b_ + " 2>/dev/null"); }
  Link(const Link&) = delete;
  Link& operator=(const Link&) = delete;

  bool ok() const { return ok_; }
  const std::string& why() const { return why_; }
  /// `argv` run inside namespace A or B.
  std::vector<std::string> InA(std::vector<std::string> argv) const { return In(a_, std::move(argv)); }
  std::vector<std::string> InB(std::vector<std::string> argv) const { return In(b_, std::move(argv)); }
  const std::string& b_interface() const { return b_; }

 private:
  static std::vector<std::string> In(const std::string& ns, std::vector<std::string> argv) {
    argv.insert(argv.begin(), {"/usr/sbin/ip", "netns", "exec", ns});
    return argv;
  }
  std::string a_, b_, why_;
  bool ok_ = false;
};

bool CanNetAdmin() { return geteuid() == 0 && access("/usr/sbin/ip", X_OK) == 0; }

/// Reads lines of `c` until one starts with `prefix` (other lines: vendor logging); that line, or "".
std::string AwaitLine(Child& c, const std::string& prefix, std::chrono::seconds within) {
  const auto deadline = std::chrono::steady_clock::now() + within;
  while (std::chrono::steady_clock::now() < deadline) {
    const std::string l = c.ReadLine(1000ms);
    if (l.rfind(prefix, 0) == 0) return l;
  }
  return {};
}

/// How often the 8 bytes of kWireMarker (little-endian, as both vendors encode on this host) occur
/// in `bytes`.
std::size_t MarkerCount(const std::string& bytes) {
  char pattern[sizeof(double)];
  std::memcpy(pattern, &testing::kWireMarker, sizeof pattern);
  const std::string needle(pattern, sizeof pattern);
  std::size_t n = 0;
  for (std::size_t at = bytes.find(needle); at != std::string::npos; at = bytes.find(needle, at + 1)) ++n;
  return n;
}

struct WireResult {
  std::size_t marker_count = 0;  ///< marker occurrences in the capture
  std::size_t capture_bytes = 0;
  bool received = false;  ///< the receiver got 20 packets of the sender
};

/// Sender (vendor `va`) in A writes marked packets as vehicle 1; receiver (`vb`) in B reads them;
/// the capture runs on B's end of the link from before either starts until the receiver has 20.
/// `dir` empty: no security.
void RunPair(const Link& link, Vendor va, Vendor vb, const std::string& dir, std::uint32_t domain,
             const std::string& pcap, WireResult* r) {
  const std::string attacker = SWARMTRACK_ATTACKER_PATH;
  Child capture(link.InB({SWARMTRACK_WIRE_CAPTURE_PATH, "--iface", link.b_interface(), "--out", pcap}));
  ASSERT_TRUE(capture.started());
  ASSERT_EQ(AwaitLine(capture, "READY", 30s), "READY") << "wire_capture did not start";
  const std::string prefix = "wire" + std::to_string(getpid()) + "/";
  auto peer = [&](Vendor v, const std::string& other, const std::string& role, const std::string& partition) {
    std::vector<std::string> a{attacker,   "--vendor",       ToString(v), "--domain", std::to_string(domain),
                               "--prefix", prefix,           "--peers",   other,      "--sender",
                               "1",        "--count-sender", "1"};
    if (!dir.empty()) {
      for (const auto& x : {"--dir", dir.c_str(), "--role", role.c_str(), "--partition", partition.c_str()}) {
        a.emplace_back(x);
      }
    }
    return a;
  };
  std::vector<std::string> sender = peer(va, "10.98.0.2", "v1-estimator", "v1");
  sender.emplace_back("--marker");
  // The receiver's identity (the world) may not write consensus: it only reads.
  std::vector<std::string> reader = peer(vb, "10.98.0.1", "world", "world");
  reader.emplace_back("--no-write");
  Child receiver(link.InB(reader));
  Child writer(link.InA(sender));
  ASSERT_TRUE(receiver.started() && writer.started());
  r->received = AwaitLine(receiver, "RECEIVED 20", 90s) == "RECEIVED 20";
  (void)writer.Terminate();
  (void)receiver.Terminate();
  ASSERT_EQ(capture.Terminate(), 0) << "wire_capture failed";
  const std::string bytes = swarmtrack::test::ReadFile(pcap);
  r->capture_bytes = bytes.size();
  r->marker_count = MarkerCount(bytes);
}

class WireTest : public ::testing::TestWithParam<std::pair<Vendor, Vendor>> {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(swarmtrack::test::MakeTempDir("wire"));
    const auto r = RunCommand(swarmtrack::test::BinDir() + "/swarmtrack-security-init " + *dir_ +
                              "/swarm --vehicles 2 --roles world,estimator >/dev/null 2>&1");
    init_ok_ = r.status == 0;
  }
  static void TearDownTestSuite() {
    // The captures stay for a look (wireshark, tcpdump -r) when a case failed.
    if (::testing::UnitTest::GetInstance()->current_test_suite()->Passed()) {
      std::error_code ec;
      fs::remove_all(*dir_, ec);
    }
    delete dir_;
  }
  static std::string* dir_;
  static bool init_ok_;
};
std::string* WireTest::dir_ = nullptr;
bool WireTest::init_ok_ = false;

TEST_P(WireTest, MarkerInPlaintextNeverInEncryptedCapture) {
  if (!CanNetAdmin()) GTEST_SKIP() << "needs root (CAP_NET_ADMIN) for network namespaces";
  ASSERT_TRUE(init_ok_) << "swarmtrack-security-init failed";
  const auto [va, vb] = GetParam();
  const auto domain = static_cast<std::uint32_t>(60 + 2 * (static_cast<int>(va) * 2 + static_cast<int>(vb)));
  Link link;
  if (!link.ok()) GTEST_SKIP() << "cannot create network namespaces here: " << link.why();
  const std::string tag = std::string(ToString(va)) + "-" + ToString(vb);
  WireResult plain, secured;
  RunPair(link, va, vb, "", domain, *dir_ + "/" + tag + "-plain.pcap", &plain);
  RunPair(link, va, vb, *dir_ + "/swarm", domain + 1, *dir_ + "/" + tag + "-secured.pcap", &secured);
  // The control: over the same link without security the marker is on the wire.
  EXPECT_TRUE(plain.received) << "unsecured pair did not exchange across the namespaces";
  EXPECT_GT(plain.marker_count, 0U) << "the marker was not found in a plaintext capture: the check is blind";
  // Secured: the same exchange happened, and the marker never crossed the wire in the clear.
  EXPECT_TRUE(secured.received) << "secured pair did not exchange across the namespaces";
  EXPECT_GT(secured.capture_bytes, 10'000U) << "the secured capture is nearly empty: nothing was captured";
  EXPECT_EQ(secured.marker_count, 0U) << "marker found in the secured capture " << *dir_ << "/" << tag
                                      << "-secured.pcap";
}

INSTANTIATE_TEST_SUITE_P(VendorPairs, WireTest,
                         ::testing::Values(std::pair{Vendor::kFastDds, Vendor::kFastDds},
                                           std::pair{Vendor::kCycloneDds, Vendor::kCycloneDds},
                                           std::pair{Vendor::kFastDds, Vendor::kCycloneDds},
                                           std::pair{Vendor::kCycloneDds, Vendor::kFastDds}),
                         [](const ::testing::TestParamInfo<std::pair<Vendor, Vendor>>& p) {
                           return std::string(p.param.first == Vendor::kFastDds ? "Fast" : "Cyclone") + "To" +
                                  (p.param.second == Vendor::kFastDds ? "Fast" : "Cyclone");
                         });

}  // namespace
}  // namespace swarmtrack::transport
