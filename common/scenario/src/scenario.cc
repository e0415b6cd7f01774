#include "swarmtrack/scenario/scenario.h"

#include <toml++/toml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "swarmtrack/scenario/field_reader.h"

namespace swarmtrack::scenario {

using internal::FieldReader;

std::uint64_t Scenario::steps() const {
  return static_cast<std::uint64_t>(std::llround(duration_s / dt_s));
}

bool Scenario::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (vehicles < 1 || vehicles > 1000) return fail("vehicles must be in [1, 1000]");
  if (!(dt_s > 0.0) || !(duration_s >= dt_s)) return fail("duration_s must be >= dt_s > 0");
  if (runs < 1) return fail("runs must be >= 1");
  if (!target.IsValid(why) || !camera.IsValid(why) || !navigation.IsValid(why) || !estimator.IsValid(why) ||
      !orbit.IsValid(why) || !vehicle.IsValid(why) || !patrol.IsValid(why)) {
    return false;
  }
  if (!(radio.range_m > 0.0)) return fail("radio.range_m must be > 0");
  if (!(radio.loss >= 0.0 && radio.loss < 1.0)) return fail("radio.loss must be in [0, 1)");
  if (!(radio.loss_per_m >= 0.0 && radio.loss_per_m <= 1.0)) return fail("radio.loss_per_m must be in [0, 1]");
  if (!(radio.delay_s >= 0.0 && radio.delay_s <= 10.0)) return fail("radio.delay_s must be in [0, 10] s");
  if (!(radio.delay_per_m_s >= 0.0 && radio.delay_per_m_s <= 0.01)) {
    return fail("radio.delay_per_m_s must be in [0, 0.01] s/m");
  }
  if (!(radio.delay_jitter_s >= 0.0 && radio.delay_jitter_s <= 10.0)) {
    return fail("radio.delay_jitter_s must be in [0, 10] s");
  }
  if (metrics.steady_after_s >= duration_s) return fail("metrics.steady_after_s must be < duration_s");
  return true;
}

core::Result<Override> ParseOverride(const std::string& text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size()) {
    return MakeError(ErrorCode::kBadOverride, "--set expects key=value, got '" + text + "'");
  }
  return Override{text.substr(0, eq), text.substr(eq + 1)};
}

namespace {

bool ApplyOverride(toml::table& root, const Override& o, std::vector<std::string>* errors) {
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + o.value);
  } catch (const toml::parse_error&) {
    parsed.insert_or_assign("v", o.value);  // a bare word, e.g. estimator=static
  }
  toml::table* table = &root;
  std::string rest = o.key;
  for (std::size_t dot = rest.find('.'); dot != std::string::npos; dot = rest.find('.')) {
    const std::string part = rest.substr(0, dot);
    rest = rest.substr(dot + 1);
    toml::node* child = table->get(part);
    if (child == nullptr) {
      table->insert(part, toml::table{});
      child = table->get(part);
    }
    if (!child->is_table()) {
      errors->push_back("--set " + o.key + ": '" + part + "' is not a section");
      return false;
    }
    table = child->as_table();
  }
  if (rest.empty()) {
    errors->push_back("--set " + o.key + ": empty field name");
    return false;
  }
  parsed.get("v")->visit([&](auto&& node) { table->insert_or_assign(rest, node); });
  return true;
}

void Read(FieldReader& r, Scenario& s) {
  r.String("name", &s.name);
  r.String("description", &s.description);
  r.Int("vehicles", &s.vehicles, 1, 1000);
  r.Real("duration_s", &s.duration_s, 1e-3, 1e6);
  r.Real("dt_s", &s.dt_s, 1e-4, 10.0);
  r.U64("seed", &s.seed);
  r.Int("runs", &s.runs, 1, 100000);
  if (const auto k = r.Choice("estimator", {"static", "dynamic"})) {
    s.estimator.kind = *k == 0 ? estimation::EstimatorKind::kStatic : estimation::EstimatorKind::kDynamic;
  }

  if (const auto k = r.Choice("target.motion", {"static", "constant-velocity", "figure-eight", "singer"})) {
    target::ParseMotionKind(
        std::vector<std::string>{"static", "constant-velocity", "figure-eight", "singer"}[static_cast<std::size_t>(*k)],
        &s.target.kind);
  }
  r.Vector2("target.position", &s.target.initial_position, 1e6);
  r.Real("target.speed", &s.target.speed_mps, 0.0, 100.0);
  r.Real("target.heading_deg", &s.target.heading_deg, -360.0, 360.0);
  r.Real("target.eight_amplitude_m", &s.target.eight_amplitude_m, 1e-3, 1e5);
  r.Real("target.eight_frequency_hz", &s.target.eight_frequency_hz, 1e-6, 10.0);
  r.Real("target.singer_alpha", &s.target.singer_alpha, 1e-9, 100.0);
  r.Real("target.singer_sigma", &s.target.singer_sigma, 0.0, 100.0);
  r.Vector2("target.singer_velocity", &s.target.singer_initial_velocity, 100.0);
  r.Vector2("target.singer_acceleration", &s.target.singer_initial_acceleration, 100.0);
  r.Real("target.singer_max_speed_mps", &s.target.singer_max_speed_mps, 1e-3, 100.0);

  r.Degrees("camera.eta_max_deg", &s.camera.eta_max_rad, 0.1, 89.0);
  r.Real("camera.range_max_m", &s.camera.range_max_m, 0.1, 1e5);
  r.Degrees("camera.bearing_sigma_deg", &s.camera.bearing_sigma_rad, 0.0, 20.0);
  r.Degrees("navigation.yaw_sigma_deg", &s.navigation.yaw_sigma_rad, 0.0, 20.0);
  r.Real("navigation.gps_sigma_m", &s.navigation.gps_sigma_m, 0.0, 100.0);

  r.Real("radio.range_m", &s.radio.range_m, 0.1, 1e6);
  r.Real("radio.loss", &s.radio.loss, 0.0, 0.99);
  r.Real("radio.neighbour_timeout_s", &s.radio.neighbour_timeout_s, 0.0, 3600.0);
  r.Real("radio.loss_per_m", &s.radio.loss_per_m, 0.0, 1.0);
  r.Real("radio.delay_s", &s.radio.delay_s, 0.0, 10.0);
  r.Real("radio.delay_per_m_s", &s.radio.delay_per_m_s, 0.0, 0.01);
  r.Real("radio.delay_jitter_s", &s.radio.delay_jitter_s, 0.0, 10.0);

  r.Real("measurement.kappa", &s.estimator.measurement.kappa, 1e-6, 1e3);
  r.Real("measurement.saturation", &s.estimator.measurement.saturation, 1e-6, 1.999999);
  r.Real("measurement.dynamic_saturation", &s.estimator.measurement.dynamic_saturation, 0.0, 1.999999);
  r.Real("measurement.along_los_ratio", &s.estimator.measurement.along_los_ratio, 1.0, 1e6);
  r.Int("measurement.forget_after_steps", &s.estimator.forget_after_steps, 0, 10000000);
  if (const auto k = r.Choice("consensus.scheme", {"ratio", "metropolis"})) {
    s.estimator.scheme = *k == 0 ? estimation::ConsensusScheme::kRatio : estimation::ConsensusScheme::kMetropolis;
  }
  r.Int("consensus.wls_rounds", &s.estimator.wls_rounds, 1, 50);
  r.Int("consensus.rounds_per_exchange", &s.estimator.rounds_per_exchange, 1, 50);

  auto& k = s.estimator.kalman;
  r.Real("dkf.accel_sigma_mps2", &k.accel_sigma_mps2, 1e-6, 1e3);
  r.Real("dkf.measurement_sigma_m", &k.measurement_sigma_m, 1e-6, 1e4);
  r.Real("dkf.innovation_weight", &k.innovation_weight, 1e-6, 1000.0);
  r.Real("dkf.initial_position_sigma_m", &k.initial_position_sigma_m, 1e-6, 1e4);
  r.Real("dkf.initial_velocity_sigma_mps", &k.initial_velocity_sigma_mps, 1e-6, 1e3);
  r.Real("dkf.lost_position_sigma_m", &k.lost_position_sigma_m, 1e-3, 1e6);
  r.Int("dkf.approach_steps", &s.estimator.approach_steps, 0, 100000);
  r.Int("dkf.coast_steps", &s.estimator.coast_steps, 0, 100000);

  r.Real("orbit.radius_m", &s.orbit.radius_m, 0.1, 1e4);
  r.Real("orbit.altitude_m", &s.orbit.altitude_m, 0.0, 1e4);
  r.Real("orbit.angular_speed_radps", &s.orbit.angular_speed_radps, -10.0, 10.0);
  r.Real("orbit.spacing_gain", &s.orbit.spacing_gain, 0.0, 10.0);
  r.Real("orbit.on_circle_tolerance_m", &s.orbit.on_circle_tolerance_m, 1e-3, 1e4);

  r.Real("vehicle.max_speed_mps", &s.vehicle.max_speed_mps, 1e-3, 200.0);
  r.Real("vehicle.max_accel_mps2", &s.vehicle.max_accel_mps2, 1e-3, 100.0);
  r.Real("vehicle.position_gain", &s.vehicle.position_gain, 1e-3, 100.0);
  r.Real("vehicle.velocity_gain", &s.vehicle.velocity_gain, 1e-3, 100.0);

  r.Vector2("patrol.area_min", &s.patrol.area_min, 1e6);
  r.Vector2("patrol.area_max", &s.patrol.area_max, 1e6);
  r.Real("patrol.speed_mps", &s.patrol.speed_mps, 1e-3, 100.0);

  if (const auto m = r.Choice("start.mode", {"circle", "random"})) {
    s.start.mode = *m == 0 ? StartMode::kCircle : StartMode::kRandom;
  }
  r.Real("start.centre_offset_m", &s.start.centre_offset_m, 0.0, 1e5);
  r.Real("start.radius_m", &s.start.radius_m, 0.0, 1e5);

  r.Real("metrics.steady_after_s", &s.metrics.steady_after_s, 0.0, 1e6);
  r.Real("metrics.tolerance_m", &s.metrics.tolerance_m, 1e-6, 1e5);
  r.Real("metrics.circle_tolerance_m", &s.metrics.circle_tolerance_m, 1e-6, 1e5);
}

void Derive(Scenario& s) {
  s.estimator.dt_s = s.dt_s;
  s.estimator.orbit_radius_m = s.orbit.radius_m;
  s.estimator.los_sigma_rad = std::max(std::hypot(s.camera.bearing_sigma_rad, s.navigation.yaw_sigma_rad), 1e-6);
  s.estimator.min_measure_sigma_m = std::max(s.navigation.gps_sigma_m, 0.01);
  s.estimator.first_guess_sigma_m = s.camera.range_max_m / 2.0;
}

}  // namespace

/// Top-level fields every scenario file must set itself (LoadScenario).
constexpr const char* kRequiredFileKeys[] = {"name", "vehicles", "duration_s", "dt_s"};

core::Result<Scenario> ParseScenario(const std::string& toml_text, const std::string& source_name,
                                     const std::vector<Override>& overrides) {
  toml::table root;
  try {
    root = toml::parse(toml_text, source_name);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << source_name << ":" << e.source().begin.line << ":" << e.source().begin.column << ": " << e.description();
    return MakeError(ErrorCode::kSyntax, s.str());
  }
  std::vector<std::string> errors;
  std::set<std::string> overridden;
  for (const Override& o : overrides) {
    if (ApplyOverride(root, o, &errors)) overridden.insert(o.key);
  }
  Scenario s;
  FieldReader reader(root, source_name, overridden);
  Read(reader, s);
  reader.ReportUnknownKeys();
  Derive(s);
  std::string why;
  if (reader.errors().empty() && !s.IsValid(&why)) reader.errors().push_back(source_name + ": " + why);
  for (auto& e : reader.errors()) errors.push_back(std::move(e));
  if (!errors.empty()) return MakeError(ErrorCode::kInvalid, core::JoinLines(errors));
  return s;
}

core::Result<Scenario> LoadScenario(const std::string& path, const std::vector<Override>& overrides) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    return MakeError(ErrorCode::kCannotRead, path + ": is a directory, not a scenario file");
  }
  std::ifstream in(path);
  if (!in) return MakeError(ErrorCode::kCannotRead, path + ": cannot open scenario file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  // A file must say what it is: built-in defaults are for ParseScenario("") (tests, --set only). An
  // empty or comment-only file, or one cut off before its head, would otherwise run the defaults
  // under the name "unnamed".
  try {
    const toml::table root = toml::parse(text, path);
    std::vector<std::string> missing;
    for (const char* key : kRequiredFileKeys) {
      if (!root.contains(key)) missing.push_back(key);
    }
    if (!missing.empty()) {
      std::string list;
      for (const auto& m : missing) list += (list.empty() ? "'" : ", '") + m + "'";
      return MakeError(ErrorCode::kIncomplete,
                       path + ": not a complete scenario file (empty, comments only or truncated?): field" +
                           (missing.size() > 1 ? "s " : " ") + list + " missing");
    }
  } catch (const toml::parse_error&) {
    // reported by ParseScenario with its position
  }
  return ParseScenario(text, path, overrides);
}

core::Result<Scenario> LoadScenarioWithSets(const std::string& path, const std::vector<std::string>& sets) {
  std::vector<Override> overrides;
  std::vector<std::string> malformed;
  for (const auto& text : sets) {
    auto o = ParseOverride(text);
    if (o) {
      overrides.push_back(std::move(o).value());
    } else {
      malformed.push_back(o.error().message);
    }
  }
  if (!malformed.empty()) return MakeError(ErrorCode::kBadOverride, core::JoinLines(malformed));
  return LoadScenario(path, overrides);
}

std::string ToToml(const Scenario& s) {
  auto vec = [](const Vec2& v) { return toml::array{v.x(), v.y()}; };
  toml::table t{
      {"name", s.name},
      {"vehicles", s.vehicles},
      {"duration_s", s.duration_s},
      {"dt_s", s.dt_s},
      {"seed", static_cast<std::int64_t>(s.seed)},
      {"runs", s.runs},
      {"estimator", estimation::ToString(s.estimator.kind)},
      {"target", toml::table{{"motion", target::ToString(s.target.kind)},
                             {"position", vec(s.target.initial_position)},
                             {"speed", s.target.speed_mps},
                             {"heading_deg", s.target.heading_deg},
                             {"eight_amplitude_m", s.target.eight_amplitude_m},
                             {"eight_frequency_hz", s.target.eight_frequency_hz},
                             {"singer_alpha", s.target.singer_alpha},
                             {"singer_sigma", s.target.singer_sigma},
                             {"singer_velocity", vec(s.target.singer_initial_velocity)},
                             {"singer_acceleration", vec(s.target.singer_initial_acceleration)},
                             {"singer_max_speed_mps", s.target.singer_max_speed_mps}}},
      {"camera", toml::table{{"eta_max_deg", RadToDeg(s.camera.eta_max_rad)},
                             {"range_max_m", s.camera.range_max_m},
                             {"bearing_sigma_deg", RadToDeg(s.camera.bearing_sigma_rad)}}},
      {"navigation", toml::table{{"yaw_sigma_deg", RadToDeg(s.navigation.yaw_sigma_rad)},
                                 {"gps_sigma_m", s.navigation.gps_sigma_m}}},
      {"radio", toml::table{{"range_m", s.radio.range_m},
                            {"loss", s.radio.loss},
                            {"neighbour_timeout_s", s.radio.neighbour_timeout_s},
                            {"loss_per_m", s.radio.loss_per_m},
                            {"delay_s", s.radio.delay_s},
                            {"delay_per_m_s", s.radio.delay_per_m_s},
                            {"delay_jitter_s", s.radio.delay_jitter_s}}},
      {"measurement", toml::table{{"kappa", s.estimator.measurement.kappa},
                                  {"saturation", s.estimator.measurement.saturation},
                                  {"dynamic_saturation", s.estimator.measurement.dynamic_saturation},
                                  {"along_los_ratio", s.estimator.measurement.along_los_ratio},
                                  {"forget_after_steps", s.estimator.forget_after_steps}}},
      {"consensus", toml::table{{"scheme", estimation::ToString(s.estimator.scheme)},
                                {"wls_rounds", s.estimator.wls_rounds},
                                {"rounds_per_exchange", s.estimator.rounds_per_exchange}}},
      {"dkf", toml::table{{"accel_sigma_mps2", s.estimator.kalman.accel_sigma_mps2},
                          {"measurement_sigma_m", s.estimator.kalman.measurement_sigma_m},
                          {"innovation_weight", s.estimator.kalman.innovation_weight},
                          {"initial_position_sigma_m", s.estimator.kalman.initial_position_sigma_m},
                          {"initial_velocity_sigma_mps", s.estimator.kalman.initial_velocity_sigma_mps},
                          {"lost_position_sigma_m", s.estimator.kalman.lost_position_sigma_m},
                          {"approach_steps", s.estimator.approach_steps},
                          {"coast_steps", s.estimator.coast_steps}}},
      {"orbit", toml::table{{"radius_m", s.orbit.radius_m},
                            {"altitude_m", s.orbit.altitude_m},
                            {"angular_speed_radps", s.orbit.angular_speed_radps},
                            {"spacing_gain", s.orbit.spacing_gain},
                            {"on_circle_tolerance_m", s.orbit.on_circle_tolerance_m}}},
      {"vehicle", toml::table{{"max_speed_mps", s.vehicle.max_speed_mps},
                              {"max_accel_mps2", s.vehicle.max_accel_mps2},
                              {"position_gain", s.vehicle.position_gain},
                              {"velocity_gain", s.vehicle.velocity_gain}}},
      {"patrol", toml::table{{"area_min", vec(s.patrol.area_min)},
                             {"area_max", vec(s.patrol.area_max)},
                             {"speed_mps", s.patrol.speed_mps}}},
      {"start", toml::table{{"mode", s.start.mode == StartMode::kCircle ? "circle" : "random"},
                            {"centre_offset_m", s.start.centre_offset_m},
                            {"radius_m", s.start.radius_m}}},
      {"metrics", toml::table{{"steady_after_s", s.metrics.steady_after_s},
                              {"tolerance_m", s.metrics.tolerance_m},
                              {"circle_tolerance_m", s.metrics.circle_tolerance_m}}},
  };
  std::ostringstream out;
  out << t;
  return out.str();
}

}  // namespace swarmtrack::scenario
