#pragma once
/// Simulated radio of `swarmtrack simulate`: the emulated radio of swarmtrack::radio (the same
/// decisions the DDS services' transport readers make). A receiver hears a packet when the sender (at
/// the position it reports) is within range C_r of the receiver's own position (radio::Within),
/// minus an independent seeded loss of probability min(1, loss + loss_per_m * distance)
/// (radio::LossProbability). The loss draw is keyed, radio::KeyedLoss over (seed, channel, sender,
/// receiver, sequence), not a stream, so it does not depend on the order in which packets are handled
/// (in one loop or in many processes).

#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "swarmtrack/core/types.h"
#include "swarmtrack/radio/radio.h"

namespace swarmtrack::sim {

/// Packet class, part of the loss hash.
enum class Channel : std::uint64_t { kState = 1, kConsensus = 2 };

/// A report's summary of the radio (radio::LinkCounters summed over the links: accepted =
/// delivered).
struct LinkCounters {
  std::uint64_t delivered = 0;
  std::uint64_t dropped_range = 0;  ///< sender beyond C_r
  std::uint64_t dropped_loss = 0;   ///< emulated loss
};

struct RadioParams {
  double range_m = 60.0;     ///< C_r, m
  double loss = 0.0;         ///< loss probability per packet and link
  double loss_per_m = 0.0;   ///< added per metre of link distance (total clamped to 1), 1/m
};

/// True when the loss emulation drops this packet.
bool LossDrops(std::uint64_t seed, Channel channel, VehicleId sender, VehicleId receiver, std::uint64_t sequence,
               double loss);

class Radio {
 public:
  /// `vehicles`: ids are 0..vehicles-1 (counters are a dense table).
  Radio(const RadioParams& params, std::uint64_t seed, std::size_t vehicles);
  /// Decides delivery of one packet and counts it.
  bool Deliver(Channel channel, VehicleId sender, const Vec3& sender_position, VehicleId receiver,
               const Vec3& receiver_position, std::uint64_t sequence);
  /// Counters of every link that carried or dropped anything, by (sender, receiver).
  std::map<std::pair<VehicleId, VehicleId>, radio::LinkCounters> links() const;
  LinkCounters Totals() const;

 private:
  RadioParams params_;
  std::uint64_t seed_;
  std::size_t vehicles_;
  std::vector<radio::LinkCounters> links_;  ///< [sender * vehicles + receiver]
};

}  // namespace swarmtrack::sim
