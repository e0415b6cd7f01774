#include "swarmtrack/chameleon/peer_leases.h"

namespace swarmtrack::chameleon {

bool PeerLeases::Reached(const PeerReports& reports, VehicleId v, std::int64_t t_ns) const {
  const auto it = peers_.find(v);
  if (it == peers_.end()) return false;
  for (auto j : it->second) {
    if (!reports.Reached(v, j, t_ns)) return false;
  }
  return true;
}

std::vector<VehicleId> PeerLeases::Rejoin(const PeerReports& reports, std::int64_t t_ns) {
  std::vector<VehicleId> back;
  for (auto it = dropped_.begin(); it != dropped_.end();) {
    if (Reached(reports, *it, t_ns)) {
      back.push_back(*it);
      it = dropped_.erase(it);
    } else {
      ++it;
    }
  }
  return back;
}

bool PeerLeases::Complete(const PeerReports& reports, std::int64_t t_ns) const {
  for (const auto& [v, ids] : peers_) {
    if (!dropped_.count(v) && !Reached(reports, v, t_ns)) return false;
  }
  return true;
}

std::vector<VehicleId> PeerLeases::Expire(const PeerReports& reports, std::int64_t t_ns) {
  std::vector<VehicleId> out;
  for (const auto& [v, ids] : peers_) {
    if (dropped_.count(v) || Reached(reports, v, t_ns)) continue;
    dropped_.insert(v);
    ++drops_;
    out.push_back(v);
  }
  return out;
}

}  // namespace swarmtrack::chameleon
