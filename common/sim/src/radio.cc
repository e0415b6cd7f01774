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
  radio::LinkCounters& c = Link(sender, receiver);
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
  return true;
}

bool Radio::Deliver(Channel channel, VehicleId sender, const Vec3& sender_position, VehicleId receiver,
                    const Vec3& receiver_position, std::uint64_t sequence) {
  if (!Hears(channel, sender, sender_position, receiver, receiver_position, sequence)) return false;
  ++Link(sender, receiver).accepted;
  return true;
}

void Radio::SendState(const protocol::VehicleStatePacket& state, VehicleId receiver, const Vec3& receiver_position,
                      core::TimePoint now) {
  SWARMTRACK_CHECK(has_delay(), "Radio::SendState without a delay: use Deliver");
  const VehicleId sender = state.header.sender;
  radio::LinkCounters& c = Link(sender, receiver);
  ++c.received;
  // Drawn for every packet offered to the link, before range and loss, as a transport reader
  // draws on arrival: the link's stream does not depend on which packets are then dropped.
  const double delay_s = state_delays_[receiver].Draw(sender, radio::Distance(state.position, receiver_position));
  held_states_[receiver].Admit(sender, state, now, delay_s, &c);
}

std::optional<protocol::VehicleStatePacket> Radio::PopState(VehicleId receiver, const Vec3& receiver_position,
                                                            core::TimePoint now) {
  SWARMTRACK_CHECK(receiver < held_states_.size(), "Radio::PopState without a delay or receiver out of range");
  while (std::optional<protocol::VehicleStatePacket> s = held_states_[receiver].PopDue(now)) {
    // Range and loss when it is due, from the receiver's position then, as a transport reader
    // decides them when its delay line releases the sample (received was counted when sent).
    radio::LinkCounters& c = Link(s->header.sender, receiver);
    if (!radio::Within(s->position, receiver_position, params_.range_m)) {
      ++c.dropped_range;
      continue;
    }
    const double loss =
        radio::LossProbability(params_.loss, params_.loss_per_m, radio::Distance(s->position, receiver_position));
    if (LossDrops(seed_, Channel::kState, s->header.sender, receiver, s->header.sequence, loss)) {
      ++c.dropped_loss;
      continue;
    }
    ++c.accepted;
    return s;
  }
  return std::nullopt;
}

bool Radio::SendConsensus(const protocol::ConsensusPacket& packet, VehicleId receiver, const Vec3& receiver_position,
                          core::TimePoint now) {
  SWARMTRACK_CHECK(has_delay(), "Radio::SendConsensus without a delay: use Deliver");
  const VehicleId sender = packet.header.sender;
  radio::LinkCounters& c = Link(sender, receiver);
  const double delay_s =
      consensus_delays_[receiver].Draw(sender, radio::Distance(packet.sender_position, receiver_position));
  if (!Hears(Channel::kConsensus, sender, packet.sender_position, receiver, receiver_position,
             packet.header.sequence)) {
    return false;
  }
  radio::DelayLine<std::pair<VehicleId, std::uint64_t>>& line = held_consensus_[receiver];
  const std::pair<VehicleId, std::uint64_t> key{sender, packet.header.sequence};
  line.Admit(sender, key, now, delay_s, &c);
  // Everything due now leaves the line: this packet if it is in time, and late packets of earlier
  // rounds that come due only now (counted late when they were sent).
  bool in_time = false;
  while (const auto due = line.PopDue(now)) in_time = in_time || *due == key;
  if (in_time) {
    ++c.accepted;
  } else {
    ++c.late;
  }
  return in_time;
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
