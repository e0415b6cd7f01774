// The Cyclone DDS XML configuration of a participant (transport.h's CycloneConfigXml). Plain text
// without Cyclone headers, so tools and tests of builds without DDS can print and check it.
#include <cstdint>
#include <cstdlib>
#include <sstream>

#include "swarmtrack/transport/transport.h"

namespace swarmtrack::transport {

namespace {
/// Above this many participants per host (the default limit; services ask 3n+17) the Cyclone
/// configuration is tuned for scale (29+ vehicles).
constexpr std::uint32_t kCycloneLargeSwarmParticipants = 100;
}  // namespace

std::string CycloneConfigXml(const TransportOptions& options) {
  // ParticipantIndex auto + a raised MaxAutoParticipantIndex: with loopback not multicast capable,
  // Cyclone discovers by unicast on well-known ports and by default allows only 10 participants per
  // domain per host. iceoryx SHM stays off (it blocks without a running iox-roudi).
  const bool multicast = options.discovery == Discovery::kMulticast;
  std::ostringstream x;
  x << "<CycloneDDS><Domain id=\"any\">"
    << "<SharedMemory><Enable>false</Enable></SharedMemory>"
    // Unicast only (discovery through the peers below): with a multicast-capable interface Cyclone
    // would send every data sample once to the multicast group, which every participant of the
    // domain receives and parses, matched reader or not: with 37 processes (12 vehicles) that is
    // 37 receptions per sample instead of the handful of readers that want it, and it was most of
    // the CPU of a lockstep run.
    // Discovery::kMulticast: multicast for SPDP only (participant announcements: one datagram per
    // period instead of one per peer port); endpoint discovery and data stay unicast.
    << "<General><AllowMulticast>" << (multicast ? "spdp" : "false") << "</AllowMulticast></General>";
  // Scale (measured, 50 vehicles = 151 participants on 2 cores): unicast-only, every reliable
  // built-in writer (SEDP, PMD, type lookup) heartbeats each of its ~150 readers separately until
  // all of them answered, and every new participant restarts that, so discovery traffic grows
  // with participants^3. With the defaults (heartbeat 100 ms, lease 10 s, 1 MiB socket buffers)
  // it saturated the host (~150k datagrams/s, receive-buffer drops) and 50 vehicles never came
  // up in 60 s. Receive buffers of 8 MB (Cyclone asks 1 MiB;
  // Linux caps it at net.core.rmem_max) always; for large swarms a 1 s heartbeat base and a 60 s
  // lease (small ones keep 100 ms and 10 s: faster recovery of a lost sample, faster expiry).
  const bool large = options.max_participants_per_host > kCycloneLargeSwarmParticipants;
  x << "<Internal><SocketReceiveBufferSize max=\"8MB\"/>";
  if (large) x << "<HeartbeatInterval>1s</HeartbeatInterval>";
  x << "</Internal>";
  x << "<Discovery>";
  if (!multicast) {
    x << "<ParticipantIndex>auto</ParticipantIndex>"
      << "<MaxAutoParticipantIndex>" << options.max_participants_per_host << "</MaxAutoParticipantIndex>";
  }
  if (large) x << "<LeaseDuration>60s</LeaseDuration>";
  // A peer silent for longer than the lease (10 s: a partition, a radio shadow) is forgotten, and
  // is found again only by its next participant announcement: by default every 80 % of the lease
  // (8 s), so after a 10.3 s partition the halves of a 6-vehicle swarm had not rediscovered each
  // other 7 s after the heal. Announce every second (one datagram per peer port per second); large
  // swarms keep the default, their discovery traffic is what limits them.
  if (!large) x << "<SPDPInterval>1s</SPDPInterval>";
  if (!multicast && !options.peers.empty()) {
    x << "<Peers>";
    for (const auto& p : options.peers) x << "<Peer Address=\"" << p << "\"/>";
    x << "</Peers>";
  }
  x << "</Discovery></Domain></CycloneDDS>";
  // Experiments and diagnostics: more configuration (XML or a file, merged over the above).
  if (const char* extra = std::getenv("SWARMTRACK_CYCLONE_CONFIG"); extra != nullptr && extra[0] != '\0') {
    x << "," << extra;
  }
  return x.str();
}

}  // namespace swarmtrack::transport
