#include "swarmtrack/report/report.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace swarmtrack::report {

nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json ToJson(const sim::BatchReport& r) {
  nlohmann::json j;
  j["scenario"] = r.scenario;
  j["runs"] = r.runs;
  j["seed"] = r.seed;
  j["vehicles"] = r.vehicles;
  j["estimator"] = r.estimator;
  j["rmse_m"] = Number(r.rmse_m);
  j["rmse_std_m"] = Number(r.rmse_std_m);
  j["converged_fraction"] = r.converged_fraction;
  j["convergence_time_s"] = Number(r.convergence_time_s);
  j["steady_state_time_s"] = Number(r.steady_state_time_s);
  j["speed_x_realtime"] = Number(r.speed_x_realtime);
  j["wall_s"] = Number(r.wall_s);
  j["radio"] = {{"delivered", r.radio.delivered},
                {"dropped_range", r.radio.dropped_range},
                {"dropped_loss", r.radio.dropped_loss}};
  if (r.radio_delay) {  // only then: a report without a delay stays what it was
    j["radio"]["late"] = r.radio.late;
    j["radio"]["late_states"] = r.radio.late_states;
  }
  j["unused_consensus_packets"] = r.unused_packets;
  nlohmann::json runs = nlohmann::json::array();
  for (const auto& m : r.per_run) {
    runs.push_back({{"rmse_m", Number(m.rmse_m)},
                    {"converged", m.converged},
                    {"convergence_time_s", Number(m.convergence_time_s)},
                    {"steady_state_time_s", Number(m.steady_state_time_s)}});
  }
  j["per_run"] = runs;
  return j;
}

void PrintTable(std::ostream& out, const sim::BatchReport& r) {
  auto num = [](double v, int prec) {
    std::ostringstream s;
    if (std::isfinite(v)) {
      s << std::fixed << std::setprecision(prec) << v;
    } else {
      s << "-";
    }
    return s.str();
  };
  out << std::left;
  out << "scenario            " << r.scenario << "\n";
  out << "estimator           " << r.estimator << "\n";
  out << "vehicles            " << r.vehicles << "\n";
  out << "runs (seed)         " << r.runs << " (" << r.seed << ")\n";
  out << "RMSE [m]            " << num(r.rmse_m, 3) << " +- " << num(r.rmse_std_m, 3) << "\n";
  out << "converged           " << num(100.0 * r.converged_fraction, 1) << " %\n";
  out << "convergence [s]     " << num(r.convergence_time_s, 2) << " (median)\n";
  out << "steady state [s]    " << num(r.steady_state_time_s, 2) << " (median)\n";
  out << "speed               " << num(r.speed_x_realtime, r.speed_x_realtime < 10.0 ? 2 : 0) << " x real time\n";
  out << "radio               " << r.radio.delivered << " delivered, " << r.radio.dropped_range
      << " beyond range, " << r.radio.dropped_loss << " lost\n";
  if (r.radio_delay) {
    out << "radio delay         " << r.radio.late << " consensus packets late for their round, " << r.radio.late_states
        << " states heard a step late or more\n";
  }
}

core::Status WriteJsonFile(const std::string& path, const nlohmann::json& j) {
  std::ofstream f(path);
  if (!f) return MakeError(ErrorCode::kCannotWrite, "cannot write " + path);
  f << j.dump(2) << "\n";
  if (!f) return MakeError(ErrorCode::kCannotWrite, "write to " + path + " failed");
  return core::Status::Ok();
}

nlohmann::json ReadJsonFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return nullptr;
  nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  return j.is_discarded() ? nlohmann::json(nullptr) : j;
}

double Percentile(std::vector<double> v, int percent) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t rank = v.size() * static_cast<std::size_t>(std::clamp(percent, 0, 100)) / 100;
  return v[std::min(v.size() - 1, rank)];
}

std::vector<std::string> SplitList(const std::string& text, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, sep);) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

}  // namespace swarmtrack::report
