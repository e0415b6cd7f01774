#pragma once
/// Admission of packets off the wire, beyond what one packet can say about itself (IsValid): does
/// its step fit the receiver's own clock, did it come from the writer that speaks for its sender,
/// and is it the only packet for its key. What no single packet (forged, replayed, duplicated or
/// buggy) may do: stall a swarm with a far-future step, make a sender's genuine packets look like
/// replays, push out the genuine packet of a key, or stop a run.
///
/// Pure state machines (no DDS): the services feed them the receiver's step, the packet's key and
/// the vendor-local identity of the DDS writer it came from (0 = unknown, e.g. in-process).

#include <cstdint>
#include <map>
#include <string>
#include <tuple>

#include "swarmtrack/core/types.h"

namespace swarmtrack::protocol {

/// Identity of a DDS writer as the receiving reader knows it (vendor-local, 0 = unknown).
using WriterId = std::uint64_t;

/// Window of steps around the receiver's own step `now` that a packet may carry: [now - behind,
/// now + ahead]. Checked from both sides, overflow-safe (a step of 2^62 or ~0 is simply outside).
struct StepWindow {
  std::uint64_t behind = 0;  ///< steps before now still accepted
  std::uint64_t ahead = 1;   ///< steps after now accepted (a neighbour that got its tick first)
  /// True when `step` is inside the window; otherwise `why` says on which side.
  bool Contains(std::uint64_t step, std::uint64_t now, std::string* why = nullptr) const;
};

/// Binds every sender id to the one DDS writer that speaks for it: the first writer that delivered
/// an admitted packet of that sender. A packet of the sender from any other writer is foreign
/// (rejected and counted). The binding moves only when the bound writer has been silent for
/// `rebind_after_steps` (receiver's steps) while the other one speaks: a restarted process (a new
/// writer) is accepted after its old writer went quiet, a second writer beside a live one never.
/// `rebind_after_steps` = 0: never rebind (the world's clock).
class WriterPin {
 public:
  explicit WriterPin(std::uint64_t rebind_after_steps) : rebind_after_(rebind_after_steps) {}
  enum class Verdict { kAccept, kForeign, kRebound };
  /// Checks one packet of `sender` from `writer` at receiver step `now`; records it when accepted.
  /// Writer 0 (unknown identity) is always accepted and never binds.
  Verdict Check(VehicleId sender, WriterId writer, std::uint64_t now);
  /// The writer bound to `sender`, 0 if none.
  WriterId Bound(VehicleId sender) const;
  std::uint64_t foreign() const { return foreign_; }
  std::uint64_t rebound() const { return rebound_; }

 private:
  struct Binding {
    WriterId writer = 0;
    std::uint64_t last_heard = 0;  ///< receiver's step of the bound writer's last packet
  };
  std::uint64_t rebind_after_;
  std::map<VehicleId, Binding> bound_;
  std::uint64_t foreign_ = 0;
  std::uint64_t rebound_ = 0;
};

/// Per (sender, step, sub-key): the fingerprint of the first packet admitted. The same packet again
/// is a duplicate; a different packet for the same key is a conflict: the key is marked and neither
/// copy may be used (the receiver asks Conflicted() before using a packet), so a forged copy that
/// came first can never push out the genuine one, and the other way round. Keys older than the
/// window are forgotten (Forget), so memory is bounded by senders x window x sub-keys.
class KeyLedger {
 public:
  enum class Verdict { kNew, kDuplicate, kConflict };
  Verdict Check(VehicleId sender, std::uint64_t step, std::uint64_t sub_key, std::uint64_t fingerprint);
  bool Conflicted(VehicleId sender, std::uint64_t step, std::uint64_t sub_key) const;
  /// Drops every key with a step < `step`.
  void Forget(std::uint64_t step);
  std::size_t size() const { return keys_.size(); }
  std::uint64_t duplicates() const { return duplicates_; }
  std::uint64_t conflicts() const { return conflicts_; }

 private:
  using Key = std::tuple<std::uint64_t, VehicleId, std::uint64_t>;  // step first: Forget erases a prefix
  struct Entry {
    std::uint64_t fingerprint = 0;
    bool conflicted = false;
  };
  std::map<Key, Entry> keys_;
  std::uint64_t duplicates_ = 0;
  std::uint64_t conflicts_ = 0;
};

/// FNV-1a over raw bytes: a packet's fingerprint for KeyLedger (not cryptographic: it tells copies
/// apart, it does not authenticate).
std::uint64_t Fingerprint(const void* data, std::size_t size, std::uint64_t h = 1469598103934665603ULL);

struct ConsensusPacket;
/// Fingerprint of the fields that carry a consensus packet's meaning (key, degree, mass, position;
/// not the header's sequence or the send stamp).
std::uint64_t Fingerprint(const ConsensusPacket& p);

}  // namespace swarmtrack::protocol
