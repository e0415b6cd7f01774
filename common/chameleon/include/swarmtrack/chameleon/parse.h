#pragma once
/// Text parsing for the `swarmtrack position` command line. Functions return the value or an error
/// (code ErrorCode::kInvalidInput) whose message names the offending entry, instead of throwing.

#include <string>
#include <string_view>
#include <vector>

#include "swarmtrack/chameleon/status.h"
#include "swarmtrack/core/result.h"
#include "swarmtrack/core/types.h"

namespace swarmtrack::chameleon {

/// "x,y,z;x,y,z;..." -> points [m]. Whitespace allowed; empty entries, missing coordinates and
/// non-finite numbers are rejected with the offending entry's 1-based index.
core::Result<std::vector<Vec3>> ParseTargets(std::string_view text);

/// "a,b,c" -> finite numbers.
core::Result<std::vector<double>> ParseDoubleList(std::string_view text);

/// One finite number, whole string consumed.
bool ParseDouble(std::string_view text, double* value);

}  // namespace swarmtrack::chameleon
