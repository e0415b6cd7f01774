// The registry of backends: the list CMake generated from the backend folders it was given
// (backend_list.inc: one SWARMTRACK_BACKEND(Name) per folder, each defining NameBackendInfo()).
#include "backends.h"

namespace swarmtrack::transport::detail {

#define SWARMTRACK_BACKEND(name) BackendInfo name##BackendInfo();
#include "swarmtrack_transport_backend_list.inc"
#undef SWARMTRACK_BACKEND

const std::vector<BackendInfo>& Backends() {
  static const std::vector<BackendInfo> all = {
#define SWARMTRACK_BACKEND(name) name##BackendInfo(),
#include "swarmtrack_transport_backend_list.inc"
#undef SWARMTRACK_BACKEND
  };
  return all;
}

const BackendInfo* FindBackend(Vendor vendor) {
  for (const BackendInfo& b : Backends()) {
    if (b.vendor == vendor) return &b;
  }
  return nullptr;
}

}  // namespace swarmtrack::transport::detail
