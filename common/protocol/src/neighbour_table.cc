#include "swarmtrack/protocol/neighbour_table.h"

namespace swarmtrack::protocol {

NeighbourTable::NeighbourTable(VehicleId self, double range_m, std::uint64_t timeout_steps)
    : self_(self), range_m_(range_m), timeout_steps_(timeout_steps) {}

void NeighbourTable::Update(const VehicleStatePacket& state, std::uint64_t step) {
  if (state.header.sender == self_) return;
  Entry& e = entries_[state.header.sender];
  e.state = state;
  e.heard_step = step;
}

std::vector<const VehicleStatePacket*> NeighbourTable::Current(const Vec3& own_position, std::uint64_t step) const {
  std::vector<const VehicleStatePacket*> out;
  for (const auto& [id, e] : entries_) {
    if (step > e.heard_step + timeout_steps_) continue;
    if ((e.state.position - own_position).norm() > range_m_) continue;
    out.push_back(&e.state);
  }
  return out;
}

std::uint16_t NeighbourTable::Degree(const Vec3& own_position, std::uint64_t step) const {
  std::uint16_t n = 0;
  for (const auto& [id, e] : entries_) {
    if (step <= e.heard_step + timeout_steps_ && (e.state.position - own_position).norm() <= range_m_) ++n;
  }
  return n;
}

}  // namespace swarmtrack::protocol
