#pragma once
/// Text parsing for the `swarmtrack position` command line. Functions return false and explain in
/// *why instead of throwing.

#include <string>
#include <string_view>
#include <vector>

#include "swarmtrack/core/types.h"

namespace swarmtrack::chameleon {

/// "x,y,z;x,y,z;..." -> points [m]. Whitespace allowed; empty entries, missing coordinates and
/// non-finite numbers are rejected with the offending entry's 1-based index.
bool ParseTargets(std::string_view text, std::vector<Vec3>* targets, std::string* why);

/// "a,b,c" -> finite numbers.
bool ParseDoubleList(std::string_view text, std::vector<double>* values, std::string* why);

/// One finite number, whole string consumed.
bool ParseDouble(std::string_view text, double* value);

}  // namespace swarmtrack::chameleon
