#include "convert.h"

#include <cstdint>

namespace swarmtrack::transport::cyclone {
#define ST_F(obj, field) (obj).field
#define ST_T(Name) ::swarmtrack_msg_##Name
#include "../convert_impl.inc"
#undef ST_F
#undef ST_T
}  // namespace swarmtrack::transport::cyclone
