#include "swarmtrack/protocol/admission.h"

#include <algorithm>

#include "swarmtrack/protocol/packets.h"

namespace swarmtrack::protocol {

bool StepWindow::Contains(std::uint64_t step, std::uint64_t now, std::string* why) const {
  // now - behind and now + ahead may wrap: compare differences instead.
  if (step < now && now - step > behind) {
    if (why != nullptr)
      *why = "step " + std::to_string(step) + " is more than " + std::to_string(behind) +
             " behind the receiver's step " + std::to_string(now);
    return false;
  }
  if (step > now && step - now > ahead) {
    if (why != nullptr)
      *why = "step " + std::to_string(step) + " is more than " + std::to_string(ahead) +
             " ahead of the receiver's step " + std::to_string(now);
    return false;
  }
  return true;
}

WriterPin::Verdict WriterPin::Check(VehicleId sender, WriterId writer, std::uint64_t now) {
  if (writer == 0) return Verdict::kAccept;
  auto it = bound_.find(sender);
  if (it == bound_.end()) {
    bound_[sender] = {writer, now};
    return Verdict::kAccept;
  }
  Binding& b = it->second;
  if (b.writer == writer) {
    b.last_heard = std::max(b.last_heard, now);
    return Verdict::kAccept;
  }
  if (rebind_after_ > 0 && now > b.last_heard && now - b.last_heard >= rebind_after_) {
    b = {writer, now};
    ++rebound_;
    return Verdict::kRebound;
  }
  ++foreign_;
  return Verdict::kForeign;
}

WriterId WriterPin::Bound(VehicleId sender) const {
  auto it = bound_.find(sender);
  return it == bound_.end() ? 0 : it->second.writer;
}

KeyLedger::Verdict KeyLedger::Check(VehicleId sender, std::uint64_t step, std::uint64_t sub_key,
                                    std::uint64_t fingerprint) {
  auto [it, inserted] = keys_.try_emplace({step, sender, sub_key}, Entry{fingerprint, false});
  if (inserted) return Verdict::kNew;
  if (it->second.fingerprint == fingerprint && !it->second.conflicted) {
    ++duplicates_;
    return Verdict::kDuplicate;
  }
  it->second.conflicted = true;
  ++conflicts_;
  return Verdict::kConflict;
}

bool KeyLedger::Conflicted(VehicleId sender, std::uint64_t step, std::uint64_t sub_key) const {
  auto it = keys_.find({step, sender, sub_key});
  return it != keys_.end() && it->second.conflicted;
}

void KeyLedger::Forget(std::uint64_t step) { keys_.erase(keys_.begin(), keys_.lower_bound(Key{step, 0, 0})); }

std::uint64_t Fingerprint(const void* data, std::size_t size, std::uint64_t h) {
  const auto* b = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) {
    h ^= b[i];
    h *= 1099511628211ULL;
  }
  return h;
}

std::uint64_t Fingerprint(const ConsensusPacket& p) {
  std::uint64_t h = Fingerprint(&p.step, sizeof p.step);
  const auto ex = static_cast<std::uint8_t>(p.exchange);
  h = Fingerprint(&ex, 1, h);
  h = Fingerprint(&p.round, 1, h);
  h = Fingerprint(&p.degree, sizeof p.degree, h);
  h = Fingerprint(&p.mass_size, 1, h);
  h = Fingerprint(p.mass.data(), sizeof(double) * std::min<std::size_t>(p.mass_size, p.mass.size()), h);
  return Fingerprint(p.sender_position.data(), sizeof(double) * 3, h);
}

}  // namespace swarmtrack::protocol
