#pragma once
/// The peer lease of a chameleon's positioning process (services/chameleon_control): at each step
/// t_k it waits for its peers (other chameleons, bearing-only UAVs) to reach t_k, each for at most
/// the lease; a peer that has not reached t_k by then is dropped, so a dead or slow peer does not
/// stall the vehicle, and rejoins once it has caught up. No I/O: the service feeds it the time and
/// the reports it received (PeerReports), and prints what it decides.
///
/// A step, as the service runs it: Rejoin(reports, t_k) once the own estimates are complete;
/// BeginLease(now); wait until Complete(reports, t_k) or lease_deadline(); Expire(reports, t_k);
/// then use the reports of the peers that are not Dropped().

#include <cstdint>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include "swarmtrack/chameleon/vehicle_model.h"
#include "swarmtrack/core/clock.h"
#include "swarmtrack/core/types.h"

namespace swarmtrack::chameleon {

/// Peer vehicle -> the target ids it shares with us.
using PeerTargets = std::map<VehicleId, std::vector<std::uint32_t>>;

class PeerLeases {
 public:
  /// `lease`: how long a step waits for a peer that has not reached its time.
  PeerLeases(PeerTargets peers, core::Duration lease) : peers_(std::move(peers)), lease_(lease) {}

  const PeerTargets& peers() const { return peers_; }
  /// Peer `v` has reached `t_ns` (ns): a report stamped >= t_ns of every target it shares with us.
  bool Reached(const PeerReports& reports, VehicleId v, std::int64_t t_ns) const;
  /// Dropped peers that have reached `t_ns` are live again; returns them (in id order).
  std::vector<VehicleId> Rejoin(const PeerReports& reports, std::int64_t t_ns);
  /// The lease of this step starts at `now`.
  void BeginLease(core::TimePoint now) { deadline_ = now + lease_; }
  core::TimePoint lease_deadline() const { return deadline_; }
  /// Every live peer has reached `t_ns`: nothing to wait for.
  bool Complete(const PeerReports& reports, std::int64_t t_ns) const;
  /// The wait is over (complete, or the lease ran out): live peers that have not reached `t_ns` are
  /// dropped until they catch up; returns them (in id order).
  std::vector<VehicleId> Expire(const PeerReports& reports, std::int64_t t_ns);
  bool Dropped(VehicleId v) const { return dropped_.count(v) != 0; }
  /// Drops so far (a peer dropped, back and dropped again counts twice).
  std::uint64_t drops() const { return drops_; }

 private:
  PeerTargets peers_;
  core::Duration lease_;
  core::TimePoint deadline_{};
  std::set<VehicleId> dropped_;
  std::uint64_t drops_ = 0;
};

}  // namespace swarmtrack::chameleon
