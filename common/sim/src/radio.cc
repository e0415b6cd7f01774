#include "swarmtrack/sim/radio.h"

#include <algorithm>

#include "swarmtrack/core/check.h"
#include "swarmtrack/radio/radio.h"

namespace swarmtrack::sim {

bool LossDrops(std::uint64_t seed, Channel channel, VehicleId sender, VehicleId receiver, std::uint64_t sequence,
               double loss) {
  return radio::KeyedLoss(seed, static_cast<std::uint64_t>(channel), sender, receiver, sequence, loss);
}

Radio::Radio(const RadioParams& params, std::uint64_t seed, std::size_t vehicles)
    : params_(params), seed_(seed), vehicles_(vehicles), links_(vehicles * vehicles) {}

std::map<std::pair<VehicleId, VehicleId>, radio::LinkCounters> Radio::links() const {
  std::map<std::pair<VehicleId, VehicleId>, radio::LinkCounters> out;
  for (std::size_t s = 0; s < vehicles_; ++s) {
    for (std::size_t r = 0; r < vehicles_; ++r) {
      const radio::LinkCounters& c = links_[s * vehicles_ + r];
      if (c.received > 0) {
        out[{static_cast<VehicleId>(s), static_cast<VehicleId>(r)}] = c;
      }
    }
  }
  return out;
}

bool Radio::Deliver(Channel channel, VehicleId sender, const Vec3& sender_position, VehicleId receiver,
                    const Vec3& receiver_position, std::uint64_t sequence) {
  SWARMTRACK_CHECK(sender < vehicles_ && receiver < vehicles_, "radio link id out of range");
  radio::LinkCounters& c = links_[sender * vehicles_ + receiver];
  ++c.received;
  if (!radio::Within(sender_position, receiver_position, params_.range_m)) {
    ++c.dropped_range;
    return false;
  }
  const double loss =
      radio::LossProbability(params_.loss, params_.loss_per_m, radio::Distance(sender_position, receiver_position));
  if (LossDrops(seed_, channel, sender, receiver, sequence, loss)) {
    ++c.dropped_loss;
    return false;
  }
  ++c.accepted;
  return true;
}

LinkCounters Radio::Totals() const {
  radio::LinkCounters sum;
  for (const auto& c : links_) sum.Add(c);
  LinkCounters t;
  t.delivered = sum.accepted;
  t.dropped_range = sum.dropped_range;
  t.dropped_loss = sum.dropped_loss;
  return t;
}

}  // namespace swarmtrack::sim
