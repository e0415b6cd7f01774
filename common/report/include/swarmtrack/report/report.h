#pragma once
/// Tables and JSON of a batch report (the same keys for `swarmtrack simulate` and `launch`).

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "swarmtrack/core/result.h"
#include "swarmtrack/report/error.h"
#include "swarmtrack/sim/metrics.h"

namespace swarmtrack::report {

/// One JSON object: scenario, runs, seed, vehicles, estimator, rmse_m, converged_fraction,
/// convergence_time_s, speed_x_realtime, and more (NaN becomes null).
nlohmann::json ToJson(const sim::BatchReport& r);
void PrintTable(std::ostream& out, const sim::BatchReport& r);

/// Writes `j` to `path`; an error (ErrorCode::kCannotWrite) naming the file on I/O failure.
core::Status WriteJsonFile(const std::string& path, const nlohmann::json& j);
/// The JSON document in `path`; null when the file is missing or not valid JSON (never throws).
nlohmann::json ReadJsonFile(const std::string& path);

/// The `percent`-th percentile of `v`, nearest rank: element floor(n * percent / 100) of the sorted
/// values (the largest for 100); 0 for an empty set. For benchmark summaries.
double Percentile(std::vector<double> v, int percent);

/// "a,b,,c" -> {"a", "b", "c"}: a command-line list, empty items dropped.
std::vector<std::string> SplitList(const std::string& text, char sep = ',');

/// NaN/inf -> null, for JSON.
nlohmann::json Number(double v);

}  // namespace swarmtrack::report
