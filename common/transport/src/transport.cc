#include "swarmtrack/transport/transport.h"

#include <arpa/inet.h>
#include <net/if.h>
#include <netinet/in.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <sstream>

#include "backends.h"

namespace swarmtrack::transport {

const char* ToString(Vendor vendor) {
  switch (vendor) {
    case Vendor::kInProcess: return "inprocess";
    case Vendor::kFastDds: return "fastdds";
    case Vendor::kCycloneDds: return "cyclonedds";
  }
  return "unknown";
}

bool ParseVendor(const std::string& text, Vendor* vendor) {
  if (text == "fastdds" || text == "fast-dds" || text == "fastrtps") {
    *vendor = Vendor::kFastDds;
  } else if (text == "cyclonedds" || text == "cyclone" || text == "cyclone-dds") {
    *vendor = Vendor::kCycloneDds;
  } else if (text == "inprocess" || text == "in-process") {
    *vendor = Vendor::kInProcess;
  } else {
    return false;
  }
  return true;
}

const char* ToString(Discovery discovery) {
  switch (discovery) {
    case Discovery::kUnicast: return "unicast";
    case Discovery::kMulticast: return "multicast";
    case Discovery::kServer: return "server";
  }
  return "unknown";
}

bool ParseDiscovery(const std::string& text, Discovery* discovery) {
  for (Discovery d : {Discovery::kUnicast, Discovery::kMulticast, Discovery::kServer}) {
    if (text == ToString(d)) {
      *discovery = d;
      return true;
    }
  }
  return false;
}

bool LoopbackHasMulticast() {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return false;
  ifreq req{};
  std::strncpy(req.ifr_name, "lo", IFNAMSIZ - 1);
  const bool ok = ioctl(fd, SIOCGIFFLAGS, &req) == 0;
  close(fd);
  return ok && (req.ifr_flags & IFF_MULTICAST) != 0 && (req.ifr_flags & IFF_UP) != 0;
}

std::uint16_t FreeLoopbackUdpPort() {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return 0;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  std::uint16_t port = 0;
  if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
      getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0) {
    port = ntohs(a.sin_port);
  }
  close(fd);
  return port;
}

bool ParseUdpAddress(const std::string& text, std::string* host, std::uint16_t* port, std::string* why) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0) {
    *why = "expected A.B.C.D:PORT, got '" + text + "'";
    return false;
  }
  const std::string h = text.substr(0, colon);
  const std::string p = text.substr(colon + 1);
  int dots = 0;
  for (char c : h) {
    if (c == '.') ++dots;
    else if (c < '0' || c > '9') dots = -100;
  }
  if (dots != 3) {
    *why = "'" + h + "' is not an IPv4 address (A.B.C.D)";
    return false;
  }
  char* end = nullptr;
  const long v = p.empty() ? 0 : std::strtol(p.c_str(), &end, 10);
  if (p.empty() || *end != '\0' || v < 1 || v > 65535) {
    *why = "port '" + p + "' is not in 1..65535";
    return false;
  }
  *host = h;
  *port = static_cast<std::uint16_t>(v);
  return true;
}

const char* ToString(MessageKind kind) {
  switch (kind) {
    case MessageKind::kVehicleState: return "VehicleState";
    case MessageKind::kGroundTruth: return "GroundTruth";
    case MessageKind::kObservation: return "Observation";
    case MessageKind::kConsensus: return "Consensus";
    case MessageKind::kTargetEstimate: return "TargetEstimate";
    case MessageKind::kSetpoint: return "Setpoint";
    case MessageKind::kHeartbeat: return "Heartbeat";
    case MessageKind::kClockTick: return "ClockTick";
    case MessageKind::kStepDone: return "StepDone";
    case MessageKind::kShotAssignment: return "ShotAssignment";
    case MessageKind::kPredictedTrajectory: return "PredictedTrajectory";
    case MessageKind::kFilmedTarget: return "FilmedTarget";
    case MessageKind::kTargetPrediction: return "TargetPrediction";
  }
  return "unknown";
}

Qos QosFor(QosClass qos_class) {
  switch (qos_class) {
    case QosClass::kState:
      return {Reliability::kBestEffort, Durability::kVolatile, History::kKeepLast, 1};
    case QosClass::kExchange:
      // Transient-local, not volatile: discovery matches a reader to a writer and the writer to the
      // reader independently, so a process can see its peers' writers (and say "ready") before
      // those writers see its reader; a volatile writer sends that reader nothing of what it wrote
      // meanwhile (step 0), and the process waits out its lease (QOS.md, "Why").
      return {Reliability::kReliable, Durability::kTransientLocal, History::kKeepLast, 32};
    case QosClass::kCommand:
      return {Reliability::kReliable, Durability::kTransientLocal, History::kKeepLast, 1};
    case QosClass::kClock:
      return {Reliability::kReliable, Durability::kTransientLocal, History::kKeepLast, 4};
  }
  return {};
}

namespace {
std::uint64_t KeyOf(VehicleId v, ProcessKind p = ProcessKind::kWorld) {
  return (std::uint64_t{v} << 8U) | static_cast<std::uint64_t>(p);
}
}  // namespace

std::uint64_t InstanceKey(const VehicleStatePacket& m) { return KeyOf(m.header.sender); }
std::uint64_t InstanceKey(const GroundTruthPacket& /*m*/) { return 0; }
std::uint64_t InstanceKey(const ObservationPacket& m) { return KeyOf(m.header.sender); }
std::uint64_t InstanceKey(const ConsensusPacket& m) { return KeyOf(m.header.sender); }
std::uint64_t InstanceKey(const TargetEstimatePacket& m) {
  return (KeyOf(m.header.sender) << 8U) | (m.target & 0xFFU);  // target < kMaxTargets
}
std::uint64_t InstanceKey(const SetpointPacket& m) { return KeyOf(m.vehicle); }
std::uint64_t InstanceKey(const HeartbeatPacket& m) { return KeyOf(m.vehicle, m.process); }
std::uint64_t InstanceKey(const ClockTickPacket& /*m*/) { return 0; }
std::uint64_t InstanceKey(const StepDonePacket& m) { return KeyOf(m.vehicle, m.process); }
std::uint64_t InstanceKey(const ShotAssignmentPacket& /*m*/) { return 0; }
std::uint64_t InstanceKey(const PredictedTrajectoryPacket& m) { return KeyOf(m.header.sender); }
std::uint64_t InstanceKey(const FilmedTargetPacket& /*m*/) { return 0; }
std::uint64_t InstanceKey(const TargetPredictionPacket& m) { return KeyOf(m.header.sender); }

bool VendorAvailable(Vendor vendor) {
  switch (vendor) {
    case Vendor::kInProcess: return true;
    case Vendor::kFastDds:
#ifdef SWARMTRACK_TRANSPORT_HAS_FASTDDS
      return true;
#else
      return false;
#endif
    case Vendor::kCycloneDds:
#ifdef SWARMTRACK_TRANSPORT_HAS_CYCLONEDDS
      return true;
#else
      return false;
#endif
  }
  return false;
}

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

Result<std::unique_ptr<Transport>> MakeTransport(Vendor vendor, const TransportOptions& options) {
  if (options.domain_id > 232) {
    return MakeError(vendor, "MakeTransport", -1, "domain_id must be 0..232");
  }
  if (options.discovery == Discovery::kServer) {
    if (vendor == Vendor::kCycloneDds) {
      return MakeError(vendor, "MakeTransport", -1,
                       "discovery 'server' is Fast DDS only (Cyclone DDS has no discovery-server client): use "
                       "unicast or multicast");
    }
    std::string host, why;
    std::uint16_t port = 0;
    if (!ParseUdpAddress(options.discovery_server, &host, &port, &why)) {
      return MakeError(vendor, "MakeTransport", -1, "discovery server address: " + why);
    }
  }
  if (options.security) {
    if (vendor == Vendor::kInProcess) {
      return MakeError(vendor, "MakeTransport", -1, "DDS Security needs a DDS vendor (fastdds or cyclonedds)");
    }
    if (!options.partition.empty()) {
      return MakeError(vendor, "MakeTransport", -1, "a partition and DDS Security exclude each other (security "
                                                    "puts each identity's writers in its own partition)");
    }
    if (options.discovery == Discovery::kServer) {
      return MakeError(vendor, "MakeTransport", -1,
                       "DDS Security with a discovery server is not supported: use unicast or multicast");
    }
    if (options.domain_id > 230) {
      return MakeError(vendor, "MakeTransport", -1, "DDS Security: domain_id must be 0..230 (Cyclone's governance "
                                                    "parser takes no larger id)");
    }
    if (options.security->writer_partition.empty() || options.security->writer_partition.find('*') != std::string::npos) {
      return MakeError(vendor, "MakeTransport", -1, "security writer partition must be a plain name (got '" +
                                                        options.security->writer_partition + "')");
    }
    if (Status st = options.security->check_files ? CheckSecurityFiles(options.security->files) : Status::Ok();
        !st.ok()) {
      TransportError e = st.error();
      e.source = ToString(vendor);
      e.operation = "MakeTransport";
      return e;
    }
  }
  Result<std::unique_ptr<detail::ParticipantBackend>> backend =
      MakeError(vendor, "MakeTransport", -1, "vendor not available in this build");
  switch (vendor) {
    case Vendor::kInProcess: backend = detail::MakeInProcessBackend(options); break;
    case Vendor::kFastDds:
#ifdef SWARMTRACK_TRANSPORT_HAS_FASTDDS
      backend = detail::MakeFastDdsBackend(options);
#endif
      break;
    case Vendor::kCycloneDds:
#ifdef SWARMTRACK_TRANSPORT_HAS_CYCLONEDDS
      backend = detail::MakeCycloneBackend(options);
#endif
      break;
  }
  if (!backend.ok()) return backend.error();
  return std::make_unique<Transport>(std::move(backend).value(), options);
}

Result<std::unique_ptr<DiscoveryServer>> MakeDiscoveryServer(const TransportOptions& options) {
  std::string host, why;
  std::uint16_t port = 0;
  if (!ParseUdpAddress(options.discovery_server, &host, &port, &why)) {
    return MakeError(Vendor::kFastDds, "MakeDiscoveryServer", -1, why);
  }
#ifdef SWARMTRACK_TRANSPORT_HAS_FASTDDS
  return detail::MakeFastDdsDiscoveryServer(options);
#else
  return MakeError(Vendor::kFastDds, "MakeDiscoveryServer", -1, "Fast DDS not available in this build");
#endif
}

}  // namespace swarmtrack::transport
