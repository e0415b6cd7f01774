#include "swarmtrack/sim/radio.h"

#include <algorithm>

#include "swarmtrack/core/check.h"
#include "swarmtrack/core/random.h"

namespace swarmtrack::sim {

bool LossDrops(std::uint64_t seed, Channel channel, VehicleId sender, VehicleId receiver, std::uint64_t sequence,
               double loss) {
  if (loss <= 0.0) return false;
  return KeyedUniform(seed, {static_cast<std::uint64_t>(StreamPurpose::kRadioLoss), static_cast<std::uint64_t>(channel),
                             sender, receiver, sequence}) < loss;
}

Radio::Radio(const RadioParams& params, std::uint64_t seed, std::size_t vehicles)
    : params_(params), seed_(seed), vehicles_(vehicles), links_(vehicles * vehicles) {}

std::map<std::pair<VehicleId, VehicleId>, LinkCounters> Radio::links() const {
  std::map<std::pair<VehicleId, VehicleId>, LinkCounters> out;
  for (std::size_t s = 0; s < vehicles_; ++s) {
    for (std::size_t r = 0; r < vehicles_; ++r) {
      const LinkCounters& c = links_[s * vehicles_ + r];
      if (c.delivered + c.dropped_range + c.dropped_loss > 0) {
        out[{static_cast<VehicleId>(s), static_cast<VehicleId>(r)}] = c;
      }
    }
  }
  return out;
}

bool Radio::Deliver(Channel channel, VehicleId sender, const Vec3& sender_position, VehicleId receiver,
                    const Vec3& receiver_position, std::uint64_t sequence) {
  SWARMTRACK_CHECK(sender < vehicles_ && receiver < vehicles_, "radio link id out of range");
  LinkCounters& c = links_[sender * vehicles_ + receiver];
  const double distance_m = (sender_position - receiver_position).norm();
  if (distance_m > params_.range_m) {
    ++c.dropped_range;
    return false;
  }
  const double loss = std::min(1.0, params_.loss + params_.loss_per_m * distance_m);
  if (LossDrops(seed_, channel, sender, receiver, sequence, loss)) {
    ++c.dropped_loss;
    return false;
  }
  ++c.delivered;
  return true;
}

LinkCounters Radio::Totals() const {
  LinkCounters t;
  for (const auto& c : links_) {
    t.delivered += c.delivered;
    t.dropped_range += c.dropped_range;
    t.dropped_loss += c.dropped_loss;
  }
  return t;
}

}  // namespace swarmtrack::sim
