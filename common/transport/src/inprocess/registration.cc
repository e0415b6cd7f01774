// The in-process bus in the registry of backends (backends.h): always built.
#include "../backends.h"

namespace swarmtrack::transport::detail {

Result<std::unique_ptr<ParticipantBackend>> MakeInProcessBackend(const TransportOptions& options);

BackendInfo InProcessBackendInfo() {
  BackendInfo b;
  b.vendor = Vendor::kInProcess;
  b.make_participant = &MakeInProcessBackend;
  return b;
}

}  // namespace swarmtrack::transport::detail
