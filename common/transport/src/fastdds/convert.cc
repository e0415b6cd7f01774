#include "convert.h"

#include <cstdint>

namespace swarmtrack::transport::fastdds {
#define ST_F(obj, field) (obj).field()
#define ST_T(Name) ::swarmtrack::msg::Name
#include "../convert_impl.inc"
#undef ST_F
#undef ST_T
}  // namespace swarmtrack::transport::fastdds
