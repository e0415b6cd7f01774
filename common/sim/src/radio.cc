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
    : params_(params), seed_(seed), vehicles_(vehicles), links_(vehicles * vehicles) {
  if (!params_.has_delay()) return;
  for (std::size_t r = 0; r < vehicles; ++r) {
    const radio::DelayModel model{seed, static_cast<VehicleId>(r), params_.delay_s, params_.delay_per_m_s,
                                  params_.delay_jitter_s};
    state_delays_.emplace_back(model, kStateDelayKind);
    consensus_delays_.emplace_back(model, kConsensusDelayKind);
  }
  held_states_.resize(vehicles);
  held_consensus_.resize(vehicles);
}

radio::LinkCounters& Radio::Link(VehicleId sender, VehicleId receiver) {
  SWARMTRACK_CHECK(sender < vehicles_ && receiver < vehicles_, "radio link id out of range");
  return links_[sender * vehicles_ + receiver];
}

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

bool Radio::Hears(Channel channel, VehicleId sender, const Vec3& sender_position, VehicleId receiver,
                  const Vec3& receiver_position, std::uint64_t sequence) {
  ++Link(sender, receiver).received;
  return InRangeAndNotLost(channel, sender, sender_position, receiver, receiver_position, sequence);
}

bool Radio::InRangeAndNotLost(Channel channel, VehicleId sender, const Vec3& sender_position, VehicleId receiver,
                              const Vec3& receiver_position, std::uint64_t sequence) {
  radio::LinkCounters& c = Link(sender, receiver);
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
  return true;
}

bool Radio::Deliver(Channel channel, VehicleId sender, const Vec3& sender_position, VehicleId receiver,
                    const Vec3& receiver_position, std::uint64_t sequence) {
  if (!Hears(channel, sender, sender_position, receiver, receiver_position, sequence)) return false;
  ++Link(sender, receiver).accepted;
  return true;
}

radio::HopSchedule HopScheduleOf(const scenario::Scenario& s) {
  return radio::HopSchedule(s.dt_s, estimation::RoundsPerStep(s.estimator));
}

radio::Hop StateHop(const radio::HopSchedule& schedule, const protocol::VehicleStatePacket& p) {
  return schedule.State(core::TimePoint{core::Duration(p.header.stamp_ns)});
}

radio::Hop ConsensusHop(const radio::HopSchedule& schedule, const estimation::EstimatorParams& params,
                        const protocol::ConsensusPacket& p) {
  return schedule.Round(core::TimePoint{core::Duration(p.header.stamp_ns)},
                        estimation::RoundInStep(params, p.exchange, p.round));
}

void Radio::SendState(const protocol::VehicleStatePacket& state, VehicleId receiver, const Vec3& receiver_position,
                      const radio::Hop& hop) {
  SWARMTRACK_CHECK(has_delay(), "Radio::SendState without a delay: use Deliver");
  const VehicleId sender = state.header.sender;
  radio::LinkCounters& c = Link(sender, receiver);
  ++c.received;
  // Drawn for every packet offered to the link, before range and loss, as a transport reader
  // draws on arrival: the link's stream does not depend on which packets are then dropped.
  const double delay_s = state_delays_[receiver].Draw(sender, radio::Distance(state.position, receiver_position));
  core::TimePoint due{};
  if (held_states_[receiver].Admit(sender, state, hop.sent, delay_s, &c, &due) && due > hop.needed) {
    ++c.late;  // heard at a later step's state read (a transport reader counts it alike)
    ++late_states_;
  }
}

std::optional<protocol::VehicleStatePacket> Radio::PopState(VehicleId receiver, const Vec3& receiver_position,
                                                            core::TimePoint read) {
  SWARMTRACK_CHECK(receiver < held_states_.size(), "Radio::PopState without a delay or receiver out of range");
  while (std::optional<protocol::VehicleStatePacket> s = held_states_[receiver].PopDue(read)) {
    // Range and loss when it is due, from the receiver's position then, as a transport reader
    // decides them when its delay line releases the sample (received was counted when sent).
    if (Passes(Channel::kState, s->header.sender, s->position, receiver, receiver_position, s->header.sequence))
      return s;
  }
  return std::nullopt;
}

bool Radio::Passes(Channel channel, VehicleId sender, const Vec3& sender_position, VehicleId receiver,
                   const Vec3& receiver_position, std::uint64_t sequence) {
  if (!InRangeAndNotLost(channel, sender, sender_position, receiver, receiver_position, sequence)) return false;
  ++Link(sender, receiver).accepted;
  return true;
}

bool Radio::SendConsensus(const protocol::ConsensusPacket& packet, VehicleId receiver, const Vec3& receiver_position,
                          const radio::Hop& hop) {
  SWARMTRACK_CHECK(has_delay(), "Radio::SendConsensus without a delay: use Deliver");
  const VehicleId sender = packet.header.sender;
  radio::LinkCounters& c = Link(sender, receiver);
  ++c.received;
  // Every packet offered to the link enters the line (range and loss are decided when it leaves,
  // as a transport reader decides them on release), so a packet out of range holds its sender's
  // next ones as it does in a reader.
  const double delay_s =
      consensus_delays_[receiver].Draw(sender, radio::Distance(packet.sender_position, receiver_position));
  radio::DelayLine<HeldConsensus>& line = held_consensus_[receiver];
  core::TimePoint due{};
  if (!line.Admit(sender, HeldConsensus{sender, packet.header.sequence, packet.sender_position}, hop.sent, delay_s, &c,
                  &due)) {
    return false;  // the line overflowed (dropped_loss)
  }
  if (due > hop.needed) {
    ++c.late;  // due after its round's read: never used
    ++late_consensus_;
  }
  // Everything due by the round's read leaves the line: this packet if it is in time, and late
  // packets of earlier rounds that come due only now (counted like a reader's: heard, range, loss,
  // then discarded as another round's). Whether this one is in time does not depend on what left
  // before: a packet that left by now was due by now, so it cannot hold this one past this read.
  bool heard = false;
  while (const auto out = line.PopDue(hop.needed)) {
    const bool passes =
        Passes(Channel::kConsensus, out->sender, out->position, receiver, receiver_position, out->sequence);
    if (out->sender == sender && out->sequence == packet.header.sequence) heard = passes;
  }
  return heard;
}

LinkCounters Radio::Totals() const {
  radio::LinkCounters sum;
  for (const auto& c : links_) sum.Add(c);
  LinkCounters t;
  t.delivered = sum.accepted;
  t.dropped_range = sum.dropped_range;
  t.dropped_loss = sum.dropped_loss;
  t.late = late_consensus_;
  t.late_states = late_states_;
  return t;
}

}  // namespace swarmtrack::sim
