#pragma once
/// Simulated radio of `swarmtrack simulate`: the emulated radio of swarmtrack::radio (the same
/// decisions the DDS services' transport readers make). A receiver hears a packet when the sender (at
/// the position it reports) is within range C_r of the receiver's own position (radio::Within),
/// minus an independent seeded loss of probability min(1, loss + loss_per_m * distance)
/// (radio::LossProbability). The loss draw is keyed, radio::KeyedLoss over (seed, channel, sender,
/// receiver, sequence), not a stream, so it does not depend on the order in which packets are handled
/// (in one loop or in many processes).
///
/// Delay (RadioParams::has_delay; SendState / SendConsensus): the simulator runs in lockstep, step k
/// at run time t_k = k dt, and each radio hop of a step has its own run time inside it
/// (radio::HopSchedule, HopScheduleOf: the states sent at t_k and read at t_k + h, round r sent at
/// t_k + (r + 1) h and read at t_k + (r + 2) h, h = 0.5 dt / (rounds + 1)), the schedule the services'
/// readers follow in a lockstep launch. A packet sent at s with delay d (radio::LinkDelays: base + per
/// metre + seeded jitter, the transport readers' draw) is due at s + d, first in first out per link: a
/// vehicle state is heard at the first state read at or after that, a consensus packet is used if it
/// is due by its own round's read and is otherwise late (counted, never used). Range and loss of a
/// held packet are decided when it is due, from the receiver's position then (a transport reader
/// decides them when its delay line releases a sample), so the counters are a reader's too.

#include <cstdint>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "swarmtrack/core/clock.h"
#include "swarmtrack/core/types.h"
#include "swarmtrack/estimation/vehicle_estimator.h"
#include "swarmtrack/protocol/packets.h"
#include "swarmtrack/radio/hop_schedule.h"
#include "swarmtrack/radio/radio.h"
#include "swarmtrack/scenario/scenario.h"

namespace swarmtrack::sim {

/// Packet class, part of the loss hash.
enum class Channel : std::uint64_t { kState = 1, kConsensus = 2 };

/// A report's summary of the radio (radio::LinkCounters summed over the links: accepted =
/// delivered).
struct LinkCounters {
  std::uint64_t delivered = 0;
  std::uint64_t dropped_range = 0;  ///< sender beyond C_r
  std::uint64_t dropped_loss = 0;   ///< emulated loss
  std::uint64_t late = 0;           ///< radio delay: consensus packets due after their round's read (unused)
  std::uint64_t late_states = 0;    ///< radio delay: vehicle states due after their step's state read (heard later)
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

/// The lockstep hop schedule of a scenario: dt and the estimator's rounds per step, the estimator's
/// round budget (radio::HopSchedule::kBudgetFraction). One for sim::Simulation and the services.
radio::HopSchedule HopScheduleOf(const scenario::Scenario& s);
/// The hop of a vehicle state: HopSchedule::State of the step its stamp starts.
radio::Hop StateHop(const radio::HopSchedule& schedule, const protocol::VehicleStatePacket& p);
/// The hop of a consensus packet: HopSchedule::Round of its round within the step
/// (estimation::RoundInStep of its exchange and round), from the step its stamp starts.
radio::Hop ConsensusHop(const radio::HopSchedule& schedule, const estimation::EstimatorParams& params,
                        const protocol::ConsensusPacket& p);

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
  /// A vehicle state sent over `hop` (HopSchedule::State of its step) to `receiver` (at
  /// `receiver_position`, for the per-metre delay): the delay is drawn and the state held until it
  /// is due (PopState); due after hop.needed it is counted late (late_states: a later step hears it).
  void SendState(const protocol::VehicleStatePacket& state, VehicleId receiver, const Vec3& receiver_position,
                 const radio::Hop& hop);
  /// The next state due at run time `read` (a state read) for `receiver`, now at
  /// `receiver_position`, that passes range and loss (decided now, as a transport reader decides them
  /// on release), if any.
  std::optional<protocol::VehicleStatePacket> PopState(VehicleId receiver, const Vec3& receiver_position,
                                                       core::TimePoint read);
  /// A consensus packet sent over `hop` (HopSchedule::Round of its round) to `receiver`: true when it
  /// is due by hop.needed, its round's read, and passes range and loss (decided then, as a reader
  /// decides them on release); a later one is counted `late` and never used (it is still counted
  /// like a reader's sample when it leaves the line: accepted or dropped).
  bool SendConsensus(const protocol::ConsensusPacket& packet, VehicleId receiver, const Vec3& receiver_position,
                     const radio::Hop& hop);
  /// Counters of every link that carried or dropped anything, by (sender, receiver).
  std::map<std::pair<VehicleId, VehicleId>, radio::LinkCounters> links() const;
  LinkCounters Totals() const;

 private:
  RadioParams params_;
  std::uint64_t seed_;
  std::size_t vehicles_;
  std::vector<radio::LinkCounters> links_;  ///< [sender * vehicles + receiver]
  radio::LinkCounters& Link(VehicleId sender, VehicleId receiver);
  /// Range and loss of one packet, counted (dropped_*): the one decision of Hears and Passes.
  bool InRangeAndNotLost(Channel channel, VehicleId sender, const Vec3& sender_position, VehicleId receiver,
                         const Vec3& receiver_position, std::uint64_t sequence);
  /// Range and loss of one packet, counted (received, dropped_*).
  bool Hears(Channel channel, VehicleId sender, const Vec3& sender_position, VehicleId receiver,
             const Vec3& receiver_position, std::uint64_t sequence);
  // With a delay, per receiver: the draws and the delay lines (a consensus packet is held by its
  // sequence only to keep the order of its sender's packets).
  std::vector<radio::LinkDelays> state_delays_;
  std::vector<radio::LinkDelays> consensus_delays_;
  std::vector<radio::DelayLine<protocol::VehicleStatePacket>> held_states_;
  /// Range, loss and counts (dropped_*, accepted) of a packet leaving a delay line.
  bool Passes(Channel channel, VehicleId sender, const Vec3& sender_position, VehicleId receiver,
              const Vec3& receiver_position, std::uint64_t sequence);
  struct HeldConsensus {
    VehicleId sender;
    std::uint64_t sequence;
    Vec3 position;  ///< the sender's, for the range test on release
  };
  std::vector<radio::DelayLine<HeldConsensus>> held_consensus_;
  std::uint64_t late_consensus_ = 0;  ///< the links' `late` counts both kinds; the report splits them
  std::uint64_t late_states_ = 0;
};

}  // namespace swarmtrack::sim
