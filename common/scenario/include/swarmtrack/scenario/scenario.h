#pragma once
/// A scenario: everything one experiment needs, read from a human-editable TOML file (with
/// comments) and validated field by field. `--set key=value` overrides any field.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "swarmtrack/control/multirotor.h"
#include "swarmtrack/control/orbit_controller.h"
#include "swarmtrack/control/patrol.h"
#include "swarmtrack/core/result.h"
#include "swarmtrack/estimation/vehicle_estimator.h"
#include "swarmtrack/scenario/error.h"
#include "swarmtrack/sensing/bearing_camera.h"
#include "swarmtrack/target/target_motion.h"

namespace swarmtrack::scenario {

/// How the vehicles start.
enum class StartMode {
  kCircle,  ///< §6.1: randomly on a circle whose centre is `centre_offset_m` from the target
  kRandom,  ///< §6.2: uniformly in the patrol area, no knowledge of the target
};

struct StartParams {
  StartMode mode = StartMode::kCircle;
  double centre_offset_m = 18.0;  ///< distance from the target to the initial centre, m
  double radius_m = 0.0;          ///< initial circle radius, m (0: the orbit radius)
};

/// Radio emulation (swarmtrack::radio), every field in the in-process simulation (sim::Radio) and in
/// the DDS services (their transport readers, seeded per link, the same on every vendor). The delay
/// is measured on the run's clock: in `simulate` and a lockstep `launch` (its RunClock) each radio
/// hop of step k has its run time (radio::HopSchedule: the states sent at k dt, round r at
/// k dt + (r + 1) h, each read one hop h = 0.5 dt / (rounds + 1) later), and a packet is heard at the
/// first read at or after its send time + delay, a consensus packet only at its own round's: a delay
/// up to h costs nothing, a longer one the rounds it makes late. `--realtime` holds on the steady
/// clock (QOS.md, "Radio emulation").
struct RadioParams {
  double range_m = 60.0;        ///< communication range C_r, m
  double loss = 0.0;            ///< independent loss probability per packet and link
  double neighbour_timeout_s = 1.0;  ///< a vehicle not heard for longer leaves the neighbour table
  double loss_per_m = 0.0;      ///< loss probability added per metre of link distance (total clamped to 1), 1/m;
                                ///< on the consensus and vehicle-state links (DDS: the estimators' readers)
  double delay_s = 0.0;         ///< emulated delay per packet and link, base part, s
  double delay_per_m_s = 0.0;   ///< delay added per metre of link distance, s/m
  double delay_jitter_s = 0.0;  ///< seeded jitter U[0, delay_jitter_s) added per packet, s
  bool has_delay() const { return delay_s > 0.0 || delay_per_m_s > 0.0 || delay_jitter_s > 0.0; }
};

/// What "converged" means for the report.
struct MetricsParams {
  double steady_after_s = 20.0;      ///< RMSE over t > steady_after_s (§6.1.2)
  double tolerance_m = 1.0;          ///< tracking: team error below this from then on
  double circle_tolerance_m = 2.0;   ///< rendezvous: every UAV within this of the target's circle
};

struct Scenario {
  std::string name = "unnamed";
  std::string description;
  int vehicles = 5;
  double duration_s = 60.0;
  double dt_s = 0.05;
  std::uint64_t seed = 1;
  int runs = 1;
  target::MotionParams target;
  sensing::CameraParams camera;
  sensing::NavigationParams navigation;
  RadioParams radio;
  estimation::EstimatorParams estimator;  ///< kind, consensus, measurement, dkf
  control::OrbitParams orbit;
  control::MultirotorParams vehicle;
  control::PatrolParams patrol;
  StartParams start;
  MetricsParams metrics;

  bool rendezvous() const { return start.mode == StartMode::kRandom; }
  std::uint64_t steps() const;
  /// Cross-field checks (each part's own IsValid plus consistency).
  bool IsValid(std::string* why) const;
};

/// A `--set key=value` override.
struct Override {
  std::string key;
  std::string value;
};
/// Splits "key=value"; an error (ErrorCode::kBadOverride) when malformed.
core::Result<Override> ParseOverride(const std::string& text);

/// Loads and validates a scenario file with overrides applied: the scenario, or an error
/// (scenario/error.h) whose message lists every problem, one per line (Error::Lines()), as
/// "FILE:LINE:COL: field 'a.b': reason" (or "--set a.b=...: ...").
core::Result<Scenario> LoadScenario(const std::string& path, const std::vector<Override>& overrides);

/// LoadScenario with overrides given as raw "key=value" strings (the command lines' --set); a
/// malformed one is reported like any other problem (every malformed one, one per line).
core::Result<Scenario> LoadScenarioWithSets(const std::string& path, const std::vector<std::string>& sets);

/// Same from TOML text (tests); `source_name` appears in the messages.
core::Result<Scenario> ParseScenario(const std::string& toml_text, const std::string& source_name,
                                     const std::vector<Override>& overrides);

/// The scenario as TOML (every field, resolved), for reports and reproducibility.
std::string ToToml(const Scenario& s);

}  // namespace swarmtrack::scenario
