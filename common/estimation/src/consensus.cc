#include "swarmtrack/estimation/consensus.h"

#include "swarmtrack/core/check.h"

#include <algorithm>
#include <cassert>
#include <vector>

namespace swarmtrack::estimation {

bool ParseConsensusScheme(const std::string& name, ConsensusScheme* scheme) {
  if (name == "ratio") {
    *scheme = ConsensusScheme::kRatio;
  } else if (name == "metropolis") {
    *scheme = ConsensusScheme::kMetropolis;
  } else {
    return false;
  }
  return true;
}

std::string ToString(ConsensusScheme scheme) {
  return scheme == ConsensusScheme::kRatio ? "ratio" : "metropolis";
}

ConsensusNode::ConsensusNode(VehicleId self, ConsensusScheme scheme) : self_(self), scheme_(scheme) {}

void ConsensusNode::Start(std::uint64_t step, protocol::Exchange exchange, const ConsensusVector& value,
                          std::uint16_t degree) {
  const int mass = static_cast<int>(value.size()) + (scheme_ == ConsensusScheme::kRatio ? 1 : 0);
  SWARMTRACK_CHECK(value.size() > 0 && mass <= static_cast<int>(protocol::kMaxConsensusMass),
                   "value size " + std::to_string(value.size()) + " does not fit a consensus packet");
  step_ = step;
  exchange_ = exchange;
  round_ = 0;
  value_size_ = static_cast<int>(value.size());
  degree_ = degree;
  emitted_ = false;
  ++epoch_;
  if (scheme_ == ConsensusScheme::kRatio) {
    state_.resize(mass);
    state_.head(value_size_) = value;
    state_[value_size_] = 1.0;
    running_sum_ = ConsensusVector::Zero(mass);
  } else {
    state_ = value;
  }
}

ConsensusNode::PeerRecord& ConsensusNode::Peer(VehicleId id) {
  // Vehicle ids are small and dense: index them directly; others (hostile or exotic) search.
  // Records persist across epochs and are reset lazily, so a step allocates nothing.
  constexpr VehicleId kDirect = 1024;
  PeerRecord* record = nullptr;
  if (id < kDirect) {
    if (peer_slot_.size() <= id) peer_slot_.resize(id + 1, -1);
    int& slot = peer_slot_[id];
    if (slot < 0) {
      slot = static_cast<int>(peers_.size());
      peers_.push_back(PeerRecord{id, epoch_, -1, {}});
    }
    record = &peers_[static_cast<std::size_t>(slot)];
  } else {
    for (auto& p : peers_) {
      if (p.id == id) record = &p;
    }
    if (record == nullptr) {
      // Bound what a hostile sender spraying ids can make us keep.
      if (peers_.size() >= 4096) {
        peers_.clear();
        peer_slot_.clear();
      }
      peers_.push_back(PeerRecord{id, epoch_, -1, {}});
      record = &peers_.back();
    }
  }
  if (record->epoch != epoch_) {
    record->epoch = epoch_;
    record->last_round = -1;
    std::fill(record->running_sum.begin(), record->running_sum.end(), 0.0);
  }
  return *record;
}

void ConsensusNode::Emit(protocol::ConsensusPacket* packet) {
  SWARMTRACK_CHECK(round_ < 256, "more than 256 rounds in one epoch do not fit the packet's round field");
  packet->step = step_;
  packet->exchange = exchange_;
  packet->round = static_cast<std::uint8_t>(round_);
  packet->degree = degree_;
  packet->mass_size = static_cast<std::uint8_t>(state_.size());
  if (scheme_ == ConsensusScheme::kRatio) {
    if (!emitted_) {
      kept_ = state_ / (1.0 + degree_);
      running_sum_ += kept_;  // each neighbour is owed the same share as we keep
      emitted_ = true;
    }
    for (Eigen::Index i = 0; i < running_sum_.size(); ++i) packet->mass[static_cast<std::size_t>(i)] = running_sum_[i];
  } else {
    for (Eigen::Index i = 0; i < state_.size(); ++i) packet->mass[static_cast<std::size_t>(i)] = state_[i];
    emitted_ = true;
  }
}

void ConsensusNode::Absorb(std::span<const protocol::ConsensusPacket> inbox) {
  pointers_.clear();
  for (const auto& p : inbox) pointers_.push_back(&p);
  Absorb(std::span<const protocol::ConsensusPacket* const>(pointers_));
}

void ConsensusNode::Absorb(std::span<const protocol::ConsensusPacket* const> inbox) {
  // Absorbing without emitting would lose this node's share: a caller bug, not a network event.
  SWARMTRACK_CHECK(emitted_, "Absorb called before Emit in this round");
  std::vector<const protocol::ConsensusPacket*>& usable = usable_;
  usable.clear();
  for (const protocol::ConsensusPacket* pp : inbox) {
    const protocol::ConsensusPacket& p = *pp;
    if (p.header.sender == self_) {
      ++counters_.own;
      continue;
    }
    if (p.step != step_ || p.exchange != exchange_) {
      ++counters_.other_epoch;
      continue;
    }
    if (p.mass_size != state_.size()) {
      ++counters_.malformed;
      continue;
    }
    usable.push_back(&p);
  }
  // Newest round first per sender, then sender order: duplicates and reordering become stale.
  std::sort(usable.begin(), usable.end(), [](const auto* a, const auto* b) {
    if (a->header.sender != b->header.sender) return a->header.sender < b->header.sender;
    return a->round > b->round;
  });
  const Eigen::Index n = state_.size();
  if (scheme_ == ConsensusScheme::kRatio) {
    ConsensusVector& next = scratch_;
    next = kept_;
    for (const auto* p : usable) {
      if (p->round > round_) {
        ++counters_.other_epoch;  // from the future: the sender is ahead of us; cannot use yet
        continue;
      }
      PeerRecord& peer = Peer(p->header.sender);
      if (static_cast<int>(p->round) <= peer.last_round) {
        ++counters_.stale_round;
        continue;
      }
      for (Eigen::Index i = 0; i < n; ++i) {
        const auto k = static_cast<std::size_t>(i);
        next[i] += p->mass[k] - peer.running_sum[k];
        peer.running_sum[k] = p->mass[k];
      }
      peer.last_round = p->round;
      ++counters_.accepted;
    }
    state_.swap(next);
  } else {
    ConsensusVector delta = ConsensusVector::Zero(n);
    for (const auto* p : usable) {
      PeerRecord& peer = Peer(p->header.sender);
      if (static_cast<int>(p->round) != round_ || p->round == peer.last_round) {
        ++counters_.stale_round;
        continue;
      }
      peer.last_round = p->round;
      const double w = 1.0 / (1.0 + std::max(degree_, p->degree));
      for (Eigen::Index i = 0; i < n; ++i) delta[i] += w * (p->mass[static_cast<std::size_t>(i)] - state_[i]);
      ++counters_.accepted;
    }
    state_ += delta;
  }
  ++round_;
  emitted_ = false;
}

ConsensusVector ConsensusNode::Average() const {
  if (scheme_ == ConsensusScheme::kMetropolis) return state_;
  const double w = state_[value_size_];
  if (!(w > 0.0)) return ConsensusVector::Zero(value_size_);
  return state_.head(value_size_) / w;
}

double ConsensusNode::Weight() const {
  return scheme_ == ConsensusScheme::kRatio ? state_[value_size_] : 1.0;
}

}  // namespace swarmtrack::estimation
