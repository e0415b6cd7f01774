#include "swarmtrack/chameleon/parse.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace swarmtrack::chameleon {

namespace {

std::string_view Trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::vector<std::string_view> Split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const auto pos = s.find(sep, start);
    if (pos == std::string_view::npos) {
      out.push_back(s.substr(start));
      break;
    }
    out.push_back(s.substr(start, pos - start));
    start = pos + 1;
  }
  return out;
}

}  // namespace

bool ParseDouble(std::string_view text, double* value) {
  const std::string s(Trim(text));
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v)) return false;
  *value = v;
  return true;
}

core::Result<std::vector<double>> ParseDoubleList(std::string_view text) {
  std::vector<double> values;
  if (Trim(text).empty()) return MakeError(ErrorCode::kInvalidInput, "empty list");
  const auto parts = Split(text, ',');
  for (std::size_t i = 0; i < parts.size(); ++i) {
    double v = 0.0;
    if (!ParseDouble(parts[i], &v)) {
      std::ostringstream m;
      m << "entry " << i + 1 << " ('" << Trim(parts[i]) << "') is not a finite number";
      return MakeError(ErrorCode::kInvalidInput, m.str());
    }
    values.push_back(v);
  }
  return values;
}

core::Result<std::vector<Vec3>> ParseTargets(std::string_view text) {
  std::vector<Vec3> targets;
  if (Trim(text).empty()) return MakeError(ErrorCode::kInvalidInput, "no targets given");
  const auto entries = Split(text, ';');
  for (std::size_t i = 0; i < entries.size(); ++i) {
    std::ostringstream m;
    m << "target " << i + 1 << " ('" << Trim(entries[i]) << "'): ";
    const auto coords = Split(entries[i], ',');
    if (coords.size() != 3)
      return MakeError(ErrorCode::kInvalidInput,
                       m.str() + "expected x,y,z, got " + std::to_string(coords.size()) + " value(s)");
    Vec3 p;
    for (Eigen::Index k = 0; k < 3; ++k) {
      if (!ParseDouble(coords[static_cast<std::size_t>(k)], &p[k]))
        return MakeError(ErrorCode::kInvalidInput,
                         m.str() + "coordinate " + std::to_string(k + 1) + " is not a finite number");
    }
    targets.push_back(p);
  }
  return targets;
}

}  // namespace swarmtrack::chameleon
