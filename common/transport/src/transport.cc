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

std::optional<Vendor> ParseVendor(const std::string& text) {
  if (text == "fastdds" || text == "fast-dds" || text == "fastrtps") return Vendor::kFastDds;
  if (text == "cyclonedds" || text == "cyclone" || text == "cyclone-dds") return Vendor::kCycloneDds;
  if (text == "inprocess" || text == "in-process") return Vendor::kInProcess;
  return std::nullopt;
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

Result<UdpAddress> ParseUdpAddress(const std::string& text) {
  const auto bad = [](std::string message) { return core::MakeError("transport", "", -1, std::move(message)); };
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0) return bad("expected A.B.C.D:PORT, got '" + text + "'");
  const std::string h = text.substr(0, colon);
  const std::string p = text.substr(colon + 1);
  int dots = 0;
  for (char c : h) {
    if (c == '.') ++dots;
    else if (c < '0' || c > '9') dots = -100;
  }
  if (dots != 3) return bad("'" + h + "' is not an IPv4 address (A.B.C.D)");
  char* end = nullptr;
  const long v = p.empty() ? 0 : std::strtol(p.c_str(), &end, 10);
  if (p.empty() || *end != '\0' || v < 1 || v > 65535) return bad("port '" + p + "' is not in 1..65535");
  return UdpAddress{h, static_cast<std::uint16_t>(v)};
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

namespace {
/// The compiled-in vendors whose entry satisfies `has`, e.g. "fastdds, cyclonedds" ("none" if none).
template <typename Pred>
std::string VendorsWhere(Pred has) {
  std::string out;
  for (const detail::BackendInfo& b : detail::Backends()) {
    if (!has(b)) continue;
    if (!out.empty()) out += ", ";
    out += ToString(b.vendor);
  }
  return out.empty() ? "none" : out;
}
bool HasDiscoveryServer(const detail::BackendInfo& b) { return b.make_discovery_server != nullptr; }
}  // namespace

std::string NoDiscoveryServerText(Vendor vendor) {
  return std::string("discovery 'server' is not available on ") + ToString(vendor) +
         " (it has no discovery-server client; vendors with one in this build: " + VendorsWhere(HasDiscoveryServer) +
         "): use unicast or multicast";
}

bool VendorAvailable(Vendor vendor) { return detail::FindBackend(vendor) != nullptr; }

VendorCapabilities CapabilitiesOf(Vendor vendor) {
  const detail::BackendInfo* b = detail::FindBackend(vendor);
  if (b == nullptr) return {};
  return VendorCapabilities{true, b->make_discovery_server != nullptr, b->security};
}

Result<std::unique_ptr<Transport>> MakeTransport(Vendor vendor, const TransportOptions& options) {
  if (options.domain_id > 232) {
    return MakeError(vendor, "MakeTransport", -1, "domain_id must be 0..232");
  }
  if (options.discovery == Discovery::kServer) {
    if (const auto address = ParseUdpAddress(options.discovery_server); !address) {
      return MakeError(vendor, "MakeTransport", -1, "discovery server address: " + address.error().message);
    }
  }
  if (options.security) {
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
  // What the options ask of the vendor, from its registry entry.
  const detail::BackendInfo* entry = detail::FindBackend(vendor);
  if (entry == nullptr) return MakeError(vendor, "MakeTransport", -1, "vendor not available in this build");
  if (options.discovery == Discovery::kServer && entry->make_discovery_server == nullptr) {
    return MakeError(vendor, "MakeTransport", -1, NoDiscoveryServerText(vendor));
  }
  if (options.security && !entry->security) {
    return MakeError(vendor, "MakeTransport", -1,
                     std::string("DDS Security needs a DDS vendor with the security plugins (in this build: ") +
                         VendorsWhere([](const detail::BackendInfo& b) { return b.security; }) + ")");
  }
  Result<std::unique_ptr<detail::ParticipantBackend>> backend = entry->make_participant(options);
  if (!backend.ok()) return backend.error();
  return std::make_unique<Transport>(std::move(backend).value(), options);
}

Result<std::unique_ptr<DiscoveryServer>> MakeDiscoveryServer(const TransportOptions& options) {
  if (const auto address = ParseUdpAddress(options.discovery_server); !address) {
    return MakeError(Vendor::kFastDds, "MakeDiscoveryServer", -1, address.error().message);
  }
  for (const detail::BackendInfo& b : detail::Backends()) {
    if (b.make_discovery_server != nullptr) return b.make_discovery_server(options);
  }
  return MakeError(Vendor::kFastDds, "MakeDiscoveryServer", -1,
                   "no vendor with a discovery server in this build (" +
                       VendorsWhere([](const detail::BackendInfo&) { return true; }) + ")");
}

}  // namespace swarmtrack::transport
