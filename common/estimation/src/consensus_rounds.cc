#include "swarmtrack/estimation/consensus_rounds.h"

#include <algorithm>

namespace swarmtrack::estimation {

using protocol::ConsensusPacket;

RoundKey KeyOf(const ConsensusPacket& p) { return {p.step, static_cast<std::uint8_t>(p.exchange), p.round}; }

ConsensusRounds::ConsensusRounds(const ConsensusRoundsConfig& config) : config_(config) {
  for (std::size_t j = 0; j < config_.vehicles; ++j) {
    if (j != config_.self) alive_.insert(static_cast<VehicleId>(j));
  }
}

std::uint64_t ConsensusRounds::SubKey(const ConsensusPacket& p) {
  return static_cast<std::uint64_t>(p.exchange) * 256U + p.round;
}

std::uint64_t ConsensusRounds::Mark(const std::map<VehicleId, std::uint64_t>& m, VehicleId j) {
  const auto it = m.find(j);
  return it == m.end() ? 0 : it->second;
}

bool ConsensusRounds::Validate(const ConsensusPacket& p, std::string* why) {
  if (!protocol::IsValid(p, why)) return false;
  if (p.header.sender >= config_.vehicles || p.header.sender == config_.self)
    return (*why = "unknown or own sender", false);
  // Only the step being computed (or the next one, from a faster neighbour) is usable.
  if (!kWindow.Contains(p.step, step_, why)) {
    ++outside_window_;
    return false;
  }
  if (static_cast<int>(p.round) >= config_.rounds_per_step) return (*why = "round beyond the rounds of a step", false);
  return true;
}

ConsensusRounds::WriterVerdict ConsensusRounds::CheckWriter(const ConsensusPacket& p, protocol::WriterId writer) {
  // The writer that speaks for the sender first (a second writer with the same sender id is
  // foreign: a forged or re-stamped copy never competes with the genuine packet, whichever arrives
  // first); then one packet per key.
  if (pin_.Check(p.header.sender, writer, step_) == protocol::WriterPin::Verdict::kForeign)
    return WriterVerdict::kForeign;
  switch (ledger_.Check(p.header.sender, p.step, SubKey(p), protocol::Fingerprint(p))) {
    case protocol::KeyLedger::Verdict::kNew:
      return WriterVerdict::kNew;
    case protocol::KeyLedger::Verdict::kDuplicate:
      return WriterVerdict::kDuplicate;
    case protocol::KeyLedger::Verdict::kConflict:
      break;
  }
  return WriterVerdict::kConflict;
}

void ConsensusRounds::ConsensusArrived(const ConsensusPacket& p) {
  seen_.insert({p.header.sender, KeyOf(p)});
  alive_.insert(p.header.sender);
}

void ConsensusRounds::StateArrived(VehicleId sender, std::uint64_t step, bool in_range) {
  state_seen_[sender] = std::max(state_seen_[sender], step + 1);
  if (in_range) state_in_range_[sender] = std::max(state_in_range_[sender], step + 1);
}

void ConsensusRounds::Deliver(const ConsensusPacket& p) { buffer_.push_back(p); }

void ConsensusRounds::BeginStep(std::uint64_t k, core::TimePoint now) {
  step_ = k;
  deadline_ = now + config_.step_budget;
}

std::size_t ConsensusRounds::StatesMissing(const Expected& expected) const {
  std::size_t m = 0;
  for (VehicleId j : alive_) {
    if ((!expected || expected(j)) && Mark(state_seen_, j) < step_ + 1) ++m;
  }
  return m;
}

std::vector<VehicleId> ConsensusRounds::EndStateWait(const Expected& expected) {
  std::vector<VehicleId> dropped;
  for (auto it = alive_.begin(); it != alive_.end();) {
    if ((!expected || expected(*it)) && Mark(state_seen_, *it) < step_ + 1) {
      dropped.push_back(*it);
      it = alive_.erase(it);
    } else {
      ++it;
    }
  }
  return dropped;
}

void ConsensusRounds::BeginRound(const ConsensusPacket& own, core::TimePoint now) {
  key_ = KeyOf(own);
  own_write_ns_ = own.send_mono_ns;
  round_start_ = now;
}

std::size_t ConsensusRounds::Missing() const {
  std::size_t m = 0;
  for (VehicleId j : alive_) {
    if (StateInRange(j) && !seen_.count({j, key_})) ++m;
  }
  return m;
}

ConsensusRounds::RoundResult ConsensusRounds::EndRound(core::TimePoint now) {
  RoundResult r;
  r.complete = Missing() == 0;
  if (r.complete && std::any_of(alive_.begin(), alive_.end(), [&](VehicleId j) { return StateInRange(j); })) {
    r.latency_us = std::chrono::duration<double, std::micro>(now - round_start_).count();
    // From the latest write among the expected packets and the own one (the senders'
    // steady_clock, shared by the processes of one host): without the skew of neighbours that
    // started the round later.
    std::int64_t last_write_ns = own_write_ns_;
    bool stamped = true;
    for (const auto& p : buffer_) {
      if (KeyOf(p) != key_ || !StateInRange(p.header.sender)) continue;
      stamped = stamped && p.send_mono_ns > 0;
      last_write_ns = std::max(last_write_ns, p.send_mono_ns);
    }
    const auto now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(now.time_since_epoch()).count();
    if (stamped) r.after_last_write_us = static_cast<double>(now_ns - last_write_ns) / 1e3;
  }
  if (!r.complete) {
    ++round_timeouts_;
    for (auto it = alive_.begin(); it != alive_.end();) {
      if (StateInRange(*it) && !seen_.count({*it, key_})) {
        r.dropped.push_back(*it);
        it = alive_.erase(it);
      } else {
        ++it;
      }
    }
  }
  std::vector<ConsensusPacket> keep;
  for (auto& p : buffer_) {
    const RoundKey pk = KeyOf(p);
    if (pk == key_ && ledger_.Conflicted(p.header.sender, p.step, SubKey(p))) {
      ++conflicted_unused_;  // a second, different copy came: neither is trusted (as if lost)
    } else if (pk == key_) {
      r.inbox.push_back(p);
    } else if (std::get<0>(pk) >= step_) {
      keep.push_back(p);  // a later round or step
    }
  }
  buffer_.swap(keep);
  return r;
}

void ConsensusRounds::EndStep() {
  ledger_.Forget(step_);  // keys of earlier steps can no longer be admitted (window)
  for (auto it = seen_.begin(); it != seen_.end();) {
    if (std::get<0>(it->second) < step_) {
      it = seen_.erase(it);
    } else {
      ++it;
    }
  }
}

}  // namespace swarmtrack::estimation
