#pragma once
/// Reads typed, range-checked fields out of a TOML table and reports every problem with its
/// location; remembers which keys it read so that unknown (misspelt) keys become errors too. The one
/// reader of every scenario file: the bearing-only scenarios (scenario.h) and the chameleon ones
/// (chameleon/vehicle_model.h). Paths are dotted keys ("radio.loss"); an element of an array of
/// tables is "targets[2].kind". An absent field leaves *out as it was (the default).

#include <toml++/toml.h>

#include <optional>
#include <set>
#include <string>
#include <vector>

#include "swarmtrack/core/types.h"

namespace swarmtrack::scenario {

class FieldReader {
 public:
  FieldReader(const toml::table& root, std::string source, std::set<std::string> overridden);

  void Real(const std::string& path, double* out, double lo, double hi);
  /// Reads degrees, stores radians.
  void Degrees(const std::string& path, double* out_rad, double lo_deg, double hi_deg);
  void Int(const std::string& path, int* out, long long lo, long long hi);
  void U64(const std::string& path, std::uint64_t* out);
  void Bool(const std::string& path, bool* out);
  void String(const std::string& path, std::string* out);
  /// A string that must be one of `allowed`: the index read; none when absent or invalid (then an
  /// error is added).
  std::optional<int> Choice(const std::string& path, const std::vector<std::string>& allowed);
  void Vector2(const std::string& path, Vec2* out, double limit);
  /// [x, y, z], each finite with |x| <= limit.
  void Vector3(const std::string& path, Vec3* out, double limit);

  /// True when the field is present (and marks it known).
  bool Has(const std::string& path);
  /// Number of tables in the array of tables at `path` ([[path]]); 0 when absent. An error when
  /// it is something else or has more than `max` entries (then 0).
  std::size_t Tables(const std::string& path, std::size_t max);

  /// Adds an error for every key present in the table that no Read call asked for.
  void ReportUnknownKeys();
  /// Adds a cross-field error (located at the field when it is present).
  void Error(const std::string& path, const std::string& reason);

  std::vector<std::string>& errors() { return errors_; }
  /// The errors, one per line ("" when none).
  std::string JoinedErrors() const;

 private:
  const toml::node* Find(const std::string& path);
  std::string Where(const std::string& path, const toml::node* node) const;
  void Walk(const toml::table& table, const std::string& prefix);

  const toml::table& root_;
  std::string source_;
  std::set<std::string> overridden_;
  std::set<std::string> known_;
  std::set<std::string> known_tables_;
  std::vector<std::string> errors_;
};

}  // namespace swarmtrack::scenario

namespace swarmtrack::scenario::internal {
using scenario::FieldReader;  // its former home
}  // namespace swarmtrack::scenario::internal
