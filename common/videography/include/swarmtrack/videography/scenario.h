#pragma once
/// Videography scenario files (TOML, `scenarios/videography/`), validated field by field like the
/// other scenarios: an unknown key, a wrong type or a value out of range is an error naming the file,
/// line and column, e.g. "scenarios/videography/paper.toml:41:10: field 'shots[2].rho_m': must be in
/// (0, 1000] (got -1)", or "--set drones: must be in [1, 100] (got 0)".
///
/// `--set key=value` overrides any field; array elements are addressed with an index, e.g.
/// `--set drones=1`, `--set planner.samples_per_shot=10`, `--set shots[3].tau_s=5` (0-based).

#include <string>
#include <vector>

#include "swarmtrack/core/result.h"
#include "swarmtrack/videography/error.h"
#include "swarmtrack/videography/planner.h"

namespace swarmtrack::videography {

/// Loads, applies the `sets` ("key=value") and validates: the scenario, or an error
/// (videography/error.h) whose message lists every problem, one per line (Error::Lines()).
core::Result<VideographyScenario> LoadVideographyScenario(const std::string& path,
                                                          const std::vector<std::string>& sets);

/// True when `path` is a TOML file with a `shots` array: a videography scenario (what `swarmtrack
/// simulate` dispatches on). False for anything else, unreadable files included.
bool IsVideographyScenarioFile(const std::string& path);

/// Same from TOML text (tests); `source_name` appears in the messages.
core::Result<VideographyScenario> ParseVideographyScenario(const std::string& toml_text, const std::string& source_name,
                                                           const std::vector<std::string>& sets);

}  // namespace swarmtrack::videography
