#include "swarmtrack/scenario/field_reader.h"

#include <cmath>
#include <sstream>

namespace swarmtrack::scenario {

FieldReader::FieldReader(const toml::table& root, std::string source, std::set<std::string> overridden)
    : root_(root), source_(std::move(source)), overridden_(std::move(overridden)) {}

const toml::node* FieldReader::Find(const std::string& path) {
  known_.insert(path);
  // Mark parent tables as known so they are not reported as unknown.
  for (std::size_t dot = path.find('.'); dot != std::string::npos; dot = path.find('.', dot + 1)) {
    const std::string parent = path.substr(0, dot);
    known_.insert(parent);
    known_tables_.insert(parent);
    // "targets[2]": the array "targets" is known too (not a section: [[targets]] holds tables).
    if (const auto bracket = parent.rfind('['); bracket != std::string::npos && parent.back() == ']')
      known_.insert(parent.substr(0, bracket));
  }
  const toml::node_view<const toml::node> view = root_.at_path(path);
  return view.node();
}

std::string FieldReader::Where(const std::string& path, const toml::node* node) const {
  std::ostringstream s;
  if (overridden_.count(path) != 0) {
    s << "--set " << path;
  } else if (node != nullptr && node->source().begin.line != 0) {
    s << source_ << ":" << node->source().begin.line << ":" << node->source().begin.column;
  } else {
    s << source_;
  }
  s << ": field '" << path << "'";
  return s.str();
}

void FieldReader::Error(const std::string& path, const std::string& reason) {
  const toml::node* node = root_.at_path(path).node();
  errors_.push_back(Where(path, node) + ": " + reason);
}

namespace {
std::string TypeName(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::table:
      return "a table";
    default:
      return "a date/time";
  }
}

std::string Range(double lo, double hi) {
  std::ostringstream s;
  s << "[" << lo << ", " << hi << "]";
  return s.str();
}
}  // namespace

void FieldReader::Real(const std::string& path, double* out, double lo, double hi) {
  const toml::node* n = Find(path);
  if (n == nullptr) return;
  std::optional<double> v;
  if (n->is_floating_point()) v = n->as_floating_point()->get();
  if (n->is_integer()) v = static_cast<double>(n->as_integer()->get());
  if (!v) {
    errors_.push_back(Where(path, n) + ": expected a number, got " + TypeName(*n));
    return;
  }
  if (!std::isfinite(*v) || *v < lo || *v > hi) {
    std::ostringstream s;
    s << ": must be in " << Range(lo, hi) << " (got " << *v << ")";
    errors_.push_back(Where(path, n) + s.str());
    return;
  }
  *out = *v;
}

void FieldReader::Degrees(const std::string& path, double* out_rad, double lo_deg, double hi_deg) {
  double deg = RadToDeg(*out_rad);
  const std::size_t before = errors_.size();
  Real(path, &deg, lo_deg, hi_deg);
  if (errors_.size() == before) *out_rad = DegToRad(deg);
}

void FieldReader::Int(const std::string& path, int* out, long long lo, long long hi) {
  const toml::node* n = Find(path);
  if (n == nullptr) return;
  if (!n->is_integer()) {
    errors_.push_back(Where(path, n) + ": expected an integer, got " + TypeName(*n));
    return;
  }
  const long long v = n->as_integer()->get();
  if (v < lo || v > hi) {
    errors_.push_back(Where(path, n) + ": must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                      "] (got " + std::to_string(v) + ")");
    return;
  }
  *out = static_cast<int>(v);
}

void FieldReader::U64(const std::string& path, std::uint64_t* out) {
  const toml::node* n = Find(path);
  if (n == nullptr) return;
  if (!n->is_integer() || n->as_integer()->get() < 0) {
    errors_.push_back(Where(path, n) + ": expected a non-negative integer");
    return;
  }
  *out = static_cast<std::uint64_t>(n->as_integer()->get());
}

void FieldReader::Bool(const std::string& path, bool* out) {
  const toml::node* n = Find(path);
  if (n == nullptr) return;
  if (!n->is_boolean()) {
    errors_.push_back(Where(path, n) + ": expected true or false, got " + TypeName(*n));
    return;
  }
  *out = n->as_boolean()->get();
}

void FieldReader::String(const std::string& path, std::string* out) {
  const toml::node* n = Find(path);
  if (n == nullptr) return;
  if (!n->is_string()) {
    errors_.push_back(Where(path, n) + ": expected a string, got " + TypeName(*n));
    return;
  }
  *out = n->as_string()->get();
}

std::optional<int> FieldReader::Choice(const std::string& path, const std::vector<std::string>& allowed) {
  const toml::node* n = root_.at_path(path).node();
  std::string value;
  const std::size_t before = errors_.size();
  String(path, &value);
  if (n == nullptr || errors_.size() != before) return std::nullopt;
  for (std::size_t i = 0; i < allowed.size(); ++i) {
    if (allowed[i] == value) return static_cast<int>(i);
  }
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  errors_.push_back(Where(path, n) + ": '" + value + "' is not one of: " + list);
  return std::nullopt;
}

namespace {
template <int N>
bool ReadVector(const toml::node* n, Eigen::Matrix<double, N, 1>* v, std::string* problem) {
  const toml::array* a = n->as_array();
  if (a == nullptr || a->size() != static_cast<std::size_t>(N)) {
    *problem = N == 2 ? "expected an array of 2 numbers [x, y]" : "expected an array of 3 numbers [x, y, z]";
    return false;
  }
  for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
    const toml::node* e = a->get(i);
    if (e != nullptr && e->is_floating_point()) {
      (*v)[static_cast<Eigen::Index>(i)] = e->as_floating_point()->get();
    } else if (e != nullptr && e->is_integer()) {
      (*v)[static_cast<Eigen::Index>(i)] = static_cast<double>(e->as_integer()->get());
    } else {
      *problem = "element " + std::to_string(i) + " is " + (e != nullptr ? TypeName(*e) : std::string("missing")) +
                 ", not a number";
      return false;
    }
  }
  return true;
}
}  // namespace

void FieldReader::Vector2(const std::string& path, Vec2* out, double limit) {
  const toml::node* n = Find(path);
  if (n == nullptr) return;
  Vec2 v;
  std::string problem;
  if (!ReadVector<2>(n, &v, &problem)) {
    errors_.push_back(Where(path, n) + ": " + problem);
    return;
  }
  if (!v.allFinite() || v.cwiseAbs().maxCoeff() > limit) {
    errors_.push_back(Where(path, n) + ": elements must be finite with |x| <= " + std::to_string(limit));
    return;
  }
  *out = v;
}

void FieldReader::Vector3(const std::string& path, Vec3* out, double limit) {
  const toml::node* n = Find(path);
  if (n == nullptr) return;
  Vec3 v;
  std::string problem;
  if (!ReadVector<3>(n, &v, &problem)) {
    errors_.push_back(Where(path, n) + ": " + problem);
    return;
  }
  if (!v.allFinite() || v.cwiseAbs().maxCoeff() > limit) {
    errors_.push_back(Where(path, n) + ": elements must be finite with |x| <= " + std::to_string(limit));
    return;
  }
  *out = v;
}

bool FieldReader::Has(const std::string& path) { return Find(path) != nullptr; }

std::size_t FieldReader::Tables(const std::string& path, std::size_t max) {
  const toml::node* n = Find(path);
  if (n == nullptr) return 0;
  const toml::array* a = n->as_array();
  if (a == nullptr || !a->is_array_of_tables()) {
    errors_.push_back(Where(path, n) + ": expected tables, written [[" + path + "]]");
    return 0;
  }
  if (a->size() > max) {
    errors_.push_back(Where(path, n) + ": at most " + std::to_string(max) + " entries (got " +
                      std::to_string(a->size()) + ")");
    return 0;
  }
  return a->size();
}

std::string FieldReader::JoinedErrors() const {
  std::string out;
  for (const auto& e : errors_) out += (out.empty() ? "" : "\n") + e;
  return out;
}

void FieldReader::Walk(const toml::table& table, const std::string& prefix) {
  for (const auto& [key, node] : table) {
    const std::string path = prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
    if (known_.count(path) == 0) {
      errors_.push_back(Where(path, &node) + ": unknown field (misspelt, or not a scenario setting)");
      continue;
    }
    if (known_tables_.count(path) != 0 && !node.is_table()) {
      errors_.push_back(Where(path, &node) + ": is a section, write it as [" + path + "]");
      continue;
    }
    if (const toml::table* sub = node.as_table(); sub != nullptr) Walk(*sub, path);
    // [[path]]: each table's keys are paths "path[i].key".
    if (const toml::array* arr = node.as_array(); arr != nullptr && arr->is_array_of_tables()) {
      for (std::size_t i = 0; i < arr->size(); ++i) Walk(*arr->get(i)->as_table(), path + "[" + std::to_string(i) + "]");
    }
  }
}

void FieldReader::ReportUnknownKeys() { Walk(root_, ""); }

}  // namespace swarmtrack::scenario
