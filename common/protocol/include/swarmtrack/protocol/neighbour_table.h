#pragma once
/// What a vehicle knows of the others from their state broadcasts: who is in radio range now.
/// Used for the consensus degree d_i and for orbit spacing, identically in the simulator and in
/// the services.

#include <cstdint>
#include <map>
#include <vector>

#include "swarmtrack/protocol/packets.h"

namespace swarmtrack::protocol {

class NeighbourTable {
 public:
  /// `range_m`: radio range C_r; `timeout_steps`: a vehicle not heard for longer is gone.
  NeighbourTable(VehicleId self, double range_m, std::uint64_t timeout_steps);

  /// Records a state broadcast heard at `step` (ignores our own).
  void Update(const VehicleStatePacket& state, std::uint64_t step);

  /// Vehicles heard within the timeout and within range of `own_position` at `step`, by id.
  std::vector<const VehicleStatePacket*> Current(const Vec3& own_position, std::uint64_t step) const;
  std::uint16_t Degree(const Vec3& own_position, std::uint64_t step) const;

 private:
  struct Entry {
    VehicleStatePacket state;
    std::uint64_t heard_step = 0;
  };
  VehicleId self_;
  double range_m_;
  std::uint64_t timeout_steps_;
  std::map<VehicleId, Entry> entries_;
};

}  // namespace swarmtrack::protocol
