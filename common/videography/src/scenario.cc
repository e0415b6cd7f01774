#include "swarmtrack/videography/scenario.h"

#include <toml++/toml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace swarmtrack::videography {

namespace {

// Reads typed, range-checked fields and names every problem with its location.
class Reader {
 public:
  Reader(std::string source, std::set<std::string> overridden)
      : source_(std::move(source)), overridden_(std::move(overridden)) {}

  std::string Where(const std::string& path, const toml::node* node) const {
    std::ostringstream s;
    if (overridden_.count(path) != 0) {
      s << "--set " << path;
    } else if (node != nullptr && node->source().begin.line != 0) {
      s << source_ << ":" << node->source().begin.line << ":" << node->source().begin.column << ": field '" << path
        << "'";
    } else {
      s << source_ << ": field '" << path << "'";
    }
    return s.str();
  }
  void Error(const std::string& path, const toml::node* node, const std::string& reason) {
    errors.push_back(Where(path, node) + ": " + reason);
  }

  std::optional<double> Number(const toml::node& n) {
    if (n.is_floating_point()) return n.as_floating_point()->get();
    if (n.is_integer()) return static_cast<double>(n.as_integer()->get());
    return std::nullopt;
  }

  void Real(const toml::table& t, const std::string& prefix, const char* key, double* out, double lo, double hi,
            bool open_lo = false) {
    const toml::node* n = t.get(key);
    if (n == nullptr) return;
    const std::string path = prefix + key;
    const auto v = Number(*n);
    if (!v) return Error(path, n, "expected a number");
    if (!std::isfinite(*v) || *v > hi || (open_lo ? *v <= lo : *v < lo)) {
      std::ostringstream s;
      s << "must be in " << (open_lo ? "(" : "[") << lo << ", " << hi << "] (got " << *v << ")";
      return Error(path, n, s.str());
    }
    *out = *v;
  }
  void Degrees(const toml::table& t, const std::string& prefix, const char* key, double* out_rad, double lo,
               double hi) {
    double deg = RadToDeg(*out_rad);
    const std::size_t before = errors.size();
    Real(t, prefix, key, &deg, lo, hi);
    if (errors.size() == before) *out_rad = DegToRad(deg);
  }
  void Int(const toml::table& t, const std::string& prefix, const char* key, int* out, long long lo, long long hi) {
    const toml::node* n = t.get(key);
    if (n == nullptr) return;
    const std::string path = prefix + key;
    if (!n->is_integer()) return Error(path, n, "expected an integer");
    const long long v = n->as_integer()->get();
    if (v < lo || v > hi) {
      return Error(
          path, n,
          "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] (got " + std::to_string(v) + ")");
    }
    *out = static_cast<int>(v);
  }
  void String(const toml::table& t, const std::string& prefix, const char* key, std::string* out) {
    const toml::node* n = t.get(key);
    if (n == nullptr) return;
    if (!n->is_string()) return Error(prefix + key, n, "expected a string");
    *out = n->as_string()->get();
  }
  // An array of numbers; `size` 0 = any length.
  void Array(const toml::table& t, const std::string& prefix, const char* key, std::vector<double>* out,
             std::size_t size, double lo, double hi) {
    const toml::node* n = t.get(key);
    if (n == nullptr) return;
    const std::string path = prefix + key;
    const toml::array* a = n->as_array();
    if (a == nullptr || (size != 0 && a->size() != size)) {
      return Error(path, n,
                   size != 0 ? "expected an array of " + std::to_string(size) + " numbers" : "expected an array");
    }
    std::vector<double> v;
    for (std::size_t i = 0; i < a->size(); ++i) {
      const auto x = Number(*a->get(i));
      if (!x || !std::isfinite(*x) || *x < lo || *x > hi) {
        std::ostringstream s;
        s << "element " << i << " must be a number in [" << lo << ", " << hi << "]";
        return Error(path, n, s.str());
      }
      v.push_back(*x);
    }
    *out = v;
  }
  void Unknown(const toml::table& t, const std::string& prefix, const std::set<std::string>& allowed) {
    for (const auto& [k, node] : t) {
      const std::string key(k.str());
      if (allowed.count(key) == 0) Error(prefix + key, &node, "unknown field (misspelt, or not a videography setting)");
    }
  }
  const toml::table* Table(const toml::table& root, const char* key) {
    const toml::node* n = root.get(key);
    if (n == nullptr) return nullptr;
    if (!n->is_table()) {
      Error(key, n, std::string("is a section, write it as [") + key + "]");
      return nullptr;
    }
    return n->as_table();
  }

  std::vector<std::string> errors;

 private:
  std::string source_;
  std::set<std::string> overridden_;
};

// Applies "a.b[2].c=value" to the table; false with a reason.
bool ApplySet(toml::table& root, const std::string& text, std::string* key_out, std::string* why) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    *why = "--set " + text + ": expected key=value";
    return false;
  }
  const std::string key = text.substr(0, eq), value = text.substr(eq + 1);
  *key_out = key;
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    parsed.insert_or_assign("v", value);  // a bare word
  }
  toml::node* cursor = &root;
  std::stringstream parts(key);
  std::string part;
  std::vector<std::string> segments;
  while (std::getline(parts, part, '.')) segments.push_back(part);
  for (std::size_t i = 0; i < segments.size(); ++i) {
    std::string name = segments[i];
    long index = -1;
    if (const std::size_t br = name.find('['); br != std::string::npos) {
      index = std::strtol(name.c_str() + br + 1, nullptr, 10);
      name = name.substr(0, br);
    }
    toml::table* table = cursor->as_table();
    if (table == nullptr || name.empty()) {
      *why = "--set " + key + ": not a field";
      return false;
    }
    const bool last = i + 1 == segments.size();
    if (last && index < 0) {
      parsed.get("v")->visit([&](auto&& node) { table->insert_or_assign(name, node); });
      return true;
    }
    toml::node* next = table->get(name);
    if (next == nullptr) {
      if (index >= 0) {
        *why = "--set " + key + ": no array '" + name + "'";
        return false;
      }
      table->insert_or_assign(name, toml::table{});
      next = table->get(name);
    }
    if (index >= 0) {
      toml::array* arr = next->as_array();
      if (arr == nullptr || index >= static_cast<long>(arr->size())) {
        *why = "--set " + key + ": index out of range";
        return false;
      }
      next = arr->get(static_cast<std::size_t>(index));
    }
    cursor = next;
  }
  *why = "--set " + key + ": not a field";
  return false;
}

void ReadScenario(const toml::table& root, Reader& r, VideographyScenario* s) {
  r.String(root, "", "name", &s->name);
  r.String(root, "", "description", &s->description);
  int seed = static_cast<int>(s->seed);
  r.Int(root, "", "seed", &seed, 0, 2147483647);
  s->seed = static_cast<std::uint64_t>(seed);
  r.Int(root, "", "drones", &s->drones, 1, 100);
  r.Unknown(root, "", {"name", "description", "seed", "drones", "target", "planner", "mpc", "obstacles", "shots"});
  if (const toml::table* t = r.Table(root, "target")) {
    LapModelParams& p = s->target;
    std::vector<double> centre{p.centre.x(), p.centre.y()};
    r.Array(*t, "target.", "centre", &centre, 2, -1e4, 1e4);
    p.centre = Vec2(centre[0], centre[1]);
    r.Real(*t, "target.", "half_length_m", &p.half_length_m, 0, 1e3, true);
    r.Real(*t, "target.", "half_width_m", &p.half_width_m, 0, 1e3, true);
    r.Real(*t, "target.", "height_m", &p.height_m, -100, 100);
    r.Real(*t, "target.", "lap_s", &p.lap_s, 1, 1e5);
    r.Real(*t, "target.", "dt_s", &p.dt_s, 0.01, 10);
    r.Real(*t, "target.", "turn_slowdown", &p.turn_slowdown, 0, 100);
    r.Array(*t, "target.", "stop_at", &p.stop_at, 0, 0, 0.999999);
    r.Real(*t, "target.", "stop_s", &p.stop_s, 0, 1e4);
    r.Real(*t, "target.", "stop_std_s", &p.stop_std_s, 0, 1e4);
    r.Real(*t, "target.", "speed_std", &p.speed_std, 0, 0.49);
    r.Real(*t, "target.", "lateral_std_m", &p.lateral_std_m, 0, 100);
    r.Unknown(*t, "target.",
              {"centre", "half_length_m", "half_width_m", "height_m", "lap_s", "dt_s", "turn_slowdown", "stop_at",
               "stop_s", "stop_std_s", "speed_std", "lateral_std_m"});
  }
  if (const toml::table* t = r.Table(root, "planner")) {
    PlannerParams& p = s->planner;
    r.Int(*t, "planner.", "warmup_laps", &p.warmup_laps, 2, 1000);
    r.Int(*t, "planner.", "trajectory_samples", &p.trajectory_samples, 1, 10000);
    r.Real(*t, "planner.", "reg_std_m", &p.reg_std_m, 0, 10);
    r.Int(*t, "planner.", "samples_per_shot", &p.samples_per_shot, 1, 1000);
    r.Real(*t, "planner.", "q_dis", &p.q_dis, 0, 1e6);
    r.Real(*t, "planner.", "q_infeasible", &p.transition.q_infeasible, 0, 1e12);
    r.Real(*t, "planner.", "q_distance", &p.transition.q_distance, 0, 1e12);
    r.Real(*t, "planner.", "drone_speed_mps", &p.drone_speed_mps, 0, 100, true);
    r.Real(*t, "planner.", "time_limit_s", &p.time_limit_s, 0, 1e5, true);
    r.Real(*t, "planner.", "path_clearance_m", &p.path_clearance_m, 0, 100);
    r.Int(*t, "planner.", "roadmap_milestones", &p.roadmap_milestones, 10, 100000);
    r.Unknown(*t, "planner.",
              {"warmup_laps", "trajectory_samples", "reg_std_m", "samples_per_shot", "q_dis", "q_infeasible",
               "q_distance", "drone_speed_mps", "time_limit_s", "path_clearance_m", "roadmap_milestones"});
  }
  if (const toml::table* t = r.Table(root, "mpc")) {
    MpcParams& p = s->mpc;
    r.Int(*t, "mpc.", "horizon", &p.horizon, 2, 60);
    r.Real(*t, "mpc.", "dt_s", &p.dt_s, 0, 1, true);
    r.Int(*t, "mpc.", "input_knot_steps", &p.input_knot_steps, 1, 60);
    r.Int(*t, "mpc.", "max_iterations", &p.max_iterations, 1, 10000);
    r.Real(*t, "mpc.", "max_wall_s", &p.max_wall_s, 0, 60);
    r.Real(*t, "mpc.", "obstacle_margin_m", &p.obstacle_margin_m, 0, 100);
    r.Real(*t, "mpc.", "safety_radius_m", &p.safety_radius_m, 0, 100);
    r.Real(*t, "mpc.", "max_speed_mps", &p.model.max_speed_mps, 0, 100, true);
    r.Real(*t, "mpc.", "min_altitude_m", &p.model.min_altitude_m, -100, 1e4);
    r.Real(*t, "mpc.", "max_altitude_m", &p.model.max_altitude_m, -100, 1e4);
    r.Degrees(*t, "mpc.", "max_tilt_deg", &p.model.max_tilt_rad, 0.1, 60);
    r.Unknown(*t, "mpc.",
              {"horizon", "dt_s", "input_knot_steps", "max_iterations", "max_wall_s", "obstacle_margin_m",
               "safety_radius_m", "max_speed_mps", "min_altitude_m", "max_altitude_m", "max_tilt_deg"});
  }
  auto tables = [&](const char* key, auto&& each) {
    const toml::node* n = root.get(key);
    if (n == nullptr) return;
    const toml::array* a = n->as_array();
    if (a == nullptr) return r.Error(key, n, std::string("expected an array of tables, write [[") + key + "]]");
    for (std::size_t i = 0; i < a->size(); ++i) {
      const std::string prefix = std::string(key) + "[" + std::to_string(i) + "].";
      if (!a->get(i)->is_table()) {
        r.Error(prefix.substr(0, prefix.size() - 1), a->get(i), "expected a table");
        continue;
      }
      each(*a->get(i)->as_table(), prefix);
    }
  };
  tables("obstacles", [&](const toml::table& t, const std::string& prefix) {
    std::vector<double> c{0, 0, 0}, ax{1, 1, 1};
    double yaw = 0.0;
    r.Array(t, prefix, "centre", &c, 3, -1e4, 1e4);
    r.Array(t, prefix, "semi_axes", &ax, 3, 1e-3, 1e4);
    r.Degrees(t, prefix, "yaw_deg", &yaw, -360, 360);
    r.Unknown(t, prefix, {"centre", "semi_axes", "yaw_deg"});
    s->obstacles.push_back(Ellipsoid::FromYaw(Vec3(c[0], c[1], c[2]), Vec3(ax[0], ax[1], ax[2]), yaw));
  });
  tables("shots", [&](const toml::table& t, const std::string& prefix) {
    Shot shot;
    r.Degrees(t, prefix, "theta_deg", &shot.theta_rad, -90, 90);
    r.Degrees(t, prefix, "psi_deg", &shot.psi_rad, -180, 180);
    r.Real(t, prefix, "rho_m", &shot.rho_m, 0, 1000, true);
    r.Real(t, prefix, "cx", &shot.cx, -2, 2);
    r.Real(t, prefix, "cy", &shot.cy, -2, 2);
    r.Real(t, prefix, "t0_s", &shot.t0_s, 0, 1e6);
    r.Real(t, prefix, "tf_s", &shot.tf_s, 0, 1e6);
    r.Real(t, prefix, "tau_s", &shot.tau_s, 0, 1e6, true);
    r.Unknown(t, prefix, {"theta_deg", "psi_deg", "rho_m", "cx", "cy", "t0_s", "tf_s", "tau_s"});
    s->shots.push_back(shot);
  });
}

}  // namespace

core::Result<VideographyScenario> ParseVideographyScenario(const std::string& toml_text, const std::string& source_name,
                                                           const std::vector<std::string>& sets) {
  toml::table root;
  try {
    root = toml::parse(toml_text, source_name);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << source_name << ":" << e.source().begin.line << ":" << e.source().begin.column << ": " << e.description();
    return MakeError(ErrorCode::kInvalidScenario, s.str());
  }
  std::vector<std::string> errors;
  std::set<std::string> overridden;
  for (const std::string& text : sets) {
    std::string key, why;
    if (ApplySet(root, text, &key, &why)) {
      overridden.insert(key);
    } else {
      errors.push_back(why);
    }
  }
  if (!errors.empty()) return MakeError(ErrorCode::kInvalidScenario, core::JoinLines(errors));
  Reader r(source_name, overridden);
  VideographyScenario s;
  ReadScenario(root, r, &s);
  errors = r.errors;
  if (errors.empty()) {
    std::string why;
    if (!s.IsValid(&why)) {
      // Every reason starts with the field it names: locate it in the file (or the --set).
      const std::size_t colon = why.find(": ");
      const std::string field = why.substr(0, colon);
      const std::string reason = colon == std::string::npos ? why : why.substr(colon + 2);
      errors.push_back(r.Where(field, root.at_path(field).node()) + ": " + reason);
    }
  }
  if (!errors.empty()) return MakeError(ErrorCode::kInvalidScenario, core::JoinLines(errors));
  return s;
}

bool IsVideographyScenarioFile(const std::string& path) {
  try {
    const toml::table root = toml::parse_file(path);
    return root.contains("shots");
  } catch (const toml::parse_error&) {
    return false;
  }
}

core::Result<VideographyScenario> LoadVideographyScenario(const std::string& path,
                                                          const std::vector<std::string>& sets) {
  std::ifstream in(path);
  if (!in) return MakeError(ErrorCode::kCannotRead, path + ": cannot open the scenario file");
  std::stringstream text;
  text << in.rdbuf();
  return ParseVideographyScenario(text.str(), path, sets);
}

}  // namespace swarmtrack::videography
