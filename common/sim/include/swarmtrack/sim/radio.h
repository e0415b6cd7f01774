#pragma once
/// Simulated radio of `swarmtrack simulate`: the emulated radio of swarmtrack::radio (the same
/// decisions the DDS services' transport readers make). A receiver hears a packet when the sender (at
/// the position it reports) is within range C_r of the receiver's own position (radio::Within),
/// minus an independent seeded loss of probability min(1, loss + loss_per_m * distance)
/// (radio::LossProbability). The loss draw is keyed, radio::KeyedLoss over (seed, channel, sender,
/// receiver, sequence), not a stream, so it does not depend on the order in which packets are handled
/// (in one loop or in many processes).
///
/// Delay (RadioParams::has_delay; SendState / SendConsensus): the simulator runs in lockstep, and a
/// lockstep run's time is the run time of its steps (step k at k * dt): everything of a step, its
/// states and all its consensus rounds, happens at that one instant. A packet sent at run time t with
/// delay d (radio::LinkDelays: base + per metre + seeded jitter, the transport readers' draw) is
/// available from run time t + d, first in first out per link: a vehicle state at the first step
/// whose run time is >= t + d (and heard then), a consensus packet with d > 0 never in time for
/// its round (the round is over at t; counted as `late`, not used). Range and loss of a held state
/// are decided when it is due, from the receiver's position then (a transport reader decides them
/// when its delay line releases a sample).

#include <cstdint>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "swarmtrack/core/clock.h"
#include "swarmtrack/core/types.h"
#include "swarmtrack/protocol/packets.h"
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
  double range_m = 60.0;        ///< C_r, m
  double loss = 0.0;            ///< loss probability per packet and link
  double loss_per_m = 0.0;      ///< added per metre of link distance (total clamped to 1), 1/m
  double delay_s = 0.0;         ///< emulated delay per packet and link, s
  double delay_per_m_s = 0.0;   ///< + per metre of link distance, s/m
  double delay_jitter_s = 0.0;  ///< + U[0, delay_jitter_s) per packet, seeded per link, s
  bool has_delay() const { return delay_s > 0.0 || delay_per_m_s > 0.0 || delay_jitter_s > 0.0; }
};

/// The delay streams' packet kinds: the transport's MessageKind of the two radio topics, so that a
/// receiver draws the same jitter here and in a transport reader.
inline constexpr std::uint64_t kStateDelayKind = radio::kVehicleStateKind;
inline constexpr std::uint64_t kConsensusDelayKind = radio::kConsensusKind;

/// True when the loss emulation drops this packet.
bool LossDrops(std::uint64_t seed, Channel channel, VehicleId sender, VehicleId receiver, std::uint64_t sequence,
               double loss);

class Radio {
 public:
  /// `vehicles`: ids are 0..vehicles-1 (counters are a dense table).
  Radio(const RadioParams& params, std::uint64_t seed, std::size_t vehicles);
  /// Decides delivery of one packet (range and loss; no delay) and counts it.
  bool Deliver(Channel channel, VehicleId sender, const Vec3& sender_position, VehicleId receiver,
               const Vec3& receiver_position, std::uint64_t sequence);
  /// True when the parameters ask for a delay (then use SendState / SendConsensus).
  bool has_delay() const { return params_.has_delay(); }
  /// A vehicle state sent at run time `now` to `receiver` (at `receiver_position`, for the
  /// per-metre delay): the delay is drawn and the state held until it is due (PopState).
  void SendState(const protocol::VehicleStatePacket& state, VehicleId receiver, const Vec3& receiver_position,
                 core::TimePoint now);
  /// The next state due at run time `now` for `receiver`, now at `receiver_position`, that passes
  /// range and loss (decided now, as a transport reader decides them on release), if any.
  std::optional<protocol::VehicleStatePacket> PopState(VehicleId receiver, const Vec3& receiver_position,
                                                       core::TimePoint now);
  /// A consensus packet sent at run time `now` to `receiver`: true when it arrives in time for its
  /// round (delay 0 and not behind a late packet of the same sender); a late one is counted `late`.
  bool SendConsensus(const protocol::ConsensusPacket& packet, VehicleId receiver, const Vec3& receiver_position,
                     core::TimePoint now);
  /// Counters of every link that carried or dropped anything, by (sender, receiver).
  std::map<std::pair<VehicleId, VehicleId>, radio::LinkCounters> links() const;
  LinkCounters Totals() const;

 private:
  RadioParams params_;
  std::uint64_t seed_;
  std::size_t vehicles_;
  std::vector<radio::LinkCounters> links_;  ///< [sender * vehicles + receiver]
  radio::LinkCounters& Link(VehicleId sender, VehicleId receiver);
  /// Range and loss of one packet, counted (received, dropped_*).
  bool Hears(Channel channel, VehicleId sender, const Vec3& sender_position, VehicleId receiver,
             const Vec3& receiver_position, std::uint64_t sequence);
  // With a delay, per receiver: the draws and the delay lines (a consensus packet is held by its
  // sequence only to keep the order of its sender's packets).
  std::vector<radio::LinkDelays> state_delays_;
  std::vector<radio::LinkDelays> consensus_delays_;
  std::vector<radio::DelayLine<protocol::VehicleStatePacket>> held_states_;
  std::vector<radio::DelayLine<std::pair<VehicleId, std::uint64_t>>> held_consensus_;  ///< (sender, sequence)
};

}  // namespace swarmtrack::sim
