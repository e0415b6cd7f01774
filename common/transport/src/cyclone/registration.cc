// Cyclone DDS in the registry of backends (backends.h). No discovery server: Cyclone DDS 0.10 has
// no discovery-server client.
#include "../backends.h"

namespace swarmtrack::transport::detail {

Result<std::unique_ptr<ParticipantBackend>> MakeCycloneBackend(const TransportOptions& options);

BackendInfo CycloneDdsBackendInfo() {
  BackendInfo b;
  b.vendor = Vendor::kCycloneDds;
  b.make_participant = &MakeCycloneBackend;
  b.security = true;
  return b;
}

}  // namespace swarmtrack::transport::detail
