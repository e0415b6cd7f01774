// Fast DDS in the registry of backends (backends.h).
#include "../backends.h"

namespace swarmtrack::transport::detail {

Result<std::unique_ptr<ParticipantBackend>> MakeFastDdsBackend(const TransportOptions& options);
Result<std::unique_ptr<DiscoveryServer>> MakeFastDdsDiscoveryServer(const TransportOptions& options);

BackendInfo FastDdsBackendInfo() {
  BackendInfo b;
  b.vendor = Vendor::kFastDds;
  b.make_participant = &MakeFastDdsBackend;
  b.make_discovery_server = &MakeFastDdsDiscoveryServer;
  b.security = true;
  return b;
}

}  // namespace swarmtrack::transport::detail
