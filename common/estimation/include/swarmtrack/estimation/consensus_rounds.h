#pragma once
/// The timing and liveness of one vehicle's consensus exchange in the distributed estimator
/// (services/estimator): which other estimators are alive, what each step and each round waits for,
/// when a wait gives up and whom it then drops, which packets are admitted (window, writer,
/// duplicates, conflicts) and which of them a round uses. No I/O: the service feeds it what its
/// readers delivered and the time, and does what it decides (the transport, the estimator object
/// and the neighbour table stay in the service).
///
/// A step k, as the service runs it:
///   BeginStep(k, now); wait (until deadline()) for the own observation, then until
///   StatesMissing() == 0; EndStateWait() drops whoever did not send a state;
///   per round: BeginRound(own packet, now), write it, wait until Missing() == 0 (or deadline());
///   EndRound(now) says whether the round completed, whom it dropped and which packets it uses;
///   EndStep().
/// Arrivals come in between, from the readers' hooks: StateArrived (every state, in range or
/// not), Validate then CheckWriter (admission of a consensus packet), ConsensusArrived (admitted
/// and in range, before the emulated loss), Deliver (taken: passed the loss too).
///
/// Liveness: every other vehicle starts alive. A vehicle that the state wait or a round waited for
/// in vain is dropped (not waited for again); any consensus packet of it that arrives in range makes
/// it alive again (a restarted or late estimator rejoins).

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "swarmtrack/core/clock.h"
#include "swarmtrack/core/types.h"
#include "swarmtrack/protocol/admission.h"
#include "swarmtrack/protocol/packets.h"

namespace swarmtrack::estimation {

/// (step, exchange, round) of a consensus packet: what a round waits for.
using RoundKey = std::tuple<std::uint64_t, std::uint8_t, std::uint8_t>;
RoundKey KeyOf(const protocol::ConsensusPacket& p);

struct ConsensusRoundsConfig {
  VehicleId self = 0;            ///< this vehicle
  std::size_t vehicles = 0;      ///< n: senders are 0..n-1
  int rounds_per_step = 1;       ///< rounds of one step (VehicleEstimator::rounds_per_step)
  core::Duration step_budget{};  ///< every wait of a step ends at BeginStep's time + this
};

class ConsensusRounds {
 public:
  /// Consensus packets of a step in [k - 1, k + 1] are admitted at step k (a neighbour a step behind
  /// or ahead), others rejected and counted.
  static constexpr protocol::StepWindow kWindow{.behind = 1, .ahead = 1};

  explicit ConsensusRounds(const ConsensusRoundsConfig& config);

  // --- Arrivals (readers' hooks, in the thread that takes) ---

  /// Stateless admission: protocol::IsValid, a sender that is another vehicle of the swarm, a step
  /// inside kWindow around the current step, a round below rounds_per_step. False: `why` says why.
  bool Validate(const protocol::ConsensusPacket& p, std::string* why);
  enum class WriterVerdict {
    kNew,        ///< admitted
    kForeign,    ///< not from the writer that speaks for the sender (protocol::WriterPin)
    kDuplicate,  ///< the same packet again for its key
    kConflict,   ///< a different packet for a key already seen: neither copy is used
  };
  /// Stateful admission of a packet that passed Validate, from DDS writer `writer` (0 unknown). Keys
  /// are not required to grow, so no packet can make a sender's genuine packets look like replays.
  WriterVerdict CheckWriter(const protocol::ConsensusPacket& p, protocol::WriterId writer);
  /// An admitted packet arrived within radio range (the emulated loss may still drop it): the round
  /// of its key has it, and its sender is alive.
  void ConsensusArrived(const protocol::ConsensusPacket& p);
  /// A vehicle state of `step` from `sender` arrived, `in_range` if within C_r.
  void StateArrived(VehicleId sender, std::uint64_t step, bool in_range);
  /// A packet the reader delivered (admitted, in range, not lost): kept until its round ends.
  void Deliver(const protocol::ConsensusPacket& p);

  // --- A step ---

  /// Step k begins at `now`: every wait of it ends at now + step_budget.
  void BeginStep(std::uint64_t k, core::TimePoint now);
  /// The current step (what admission windows are centred on; stable address for the hooks).
  const std::uint64_t& step() const { return step_; }
  core::TimePoint deadline() const { return deadline_; }

  /// Whom the step waits for: a predicate on vehicle ids (all, or with the radio range in the
  /// network those the truth puts within C_r). Empty: everyone.
  using Expected = std::function<bool(VehicleId)>;
  /// Alive vehicles, expected this step, whose state of the step has not arrived.
  std::size_t StatesMissing(const Expected& expected = {}) const;
  /// The state wait is over: drops the vehicles StatesMissing counts and returns them.
  std::vector<VehicleId> EndStateWait(const Expected& expected = {});

  /// A round begins: the own packet (its key is the round's; its send_mono_ns the time of its
  /// write, for the latency after the last write), at `now`.
  void BeginRound(const protocol::ConsensusPacket& own, core::TimePoint now);
  /// Alive vehicles whose state of this step arrived in range and whose packet for this round has
  /// not arrived: the round is complete when none is. Whether a packet is waited for does not depend
  /// on the loss draw of the state (only on its arrival), as in sim::Simulation.
  std::size_t Missing() const;
  struct RoundResult {
    bool complete = false;                         ///< nothing was missing when the wait ended
    std::vector<VehicleId> dropped;                ///< incomplete: who was missing (now dropped)
    std::vector<protocol::ConsensusPacket> inbox;  ///< the packets of the round to use
    /// Complete with someone to wait for: own write -> end, microseconds.
    std::optional<double> latency_us;
    /// The same from the latest write of the round (own or expected neighbour's send stamps), when
    /// every expected packet carried a stamp.
    std::optional<double> after_last_write_us;
  };
  /// The round's wait ended at `now`.
  RoundResult EndRound(core::TimePoint now);
  /// The step is over: keys of earlier steps are forgotten.
  void EndStep();

  // --- State and counters ---
  const std::set<VehicleId>& alive() const { return alive_; }
  bool Alive(VehicleId j) const { return alive_.count(j) != 0; }
  std::uint64_t round_timeouts() const { return round_timeouts_; }
  std::uint64_t outside_window() const { return outside_window_; }
  std::uint64_t foreign_writer() const { return pin_.foreign(); }
  std::uint64_t rebound() const { return pin_.rebound(); }
  std::uint64_t duplicates() const { return ledger_.duplicates(); }
  std::uint64_t conflicts() const { return ledger_.conflicts(); }
  /// Packets of a round not used because a second, different copy of their key came.
  std::uint64_t conflicted_unused() const { return conflicted_unused_; }

 private:
  static std::uint64_t SubKey(const protocol::ConsensusPacket& p);
  static std::uint64_t Mark(const std::map<VehicleId, std::uint64_t>& m, VehicleId j);
  bool StateInRange(VehicleId j) const { return Mark(state_in_range_, j) == step_ + 1; }

  ConsensusRoundsConfig config_;
  std::uint64_t step_ = 0;
  core::TimePoint deadline_{};
  std::set<VehicleId> alive_;
  std::map<VehicleId, std::uint64_t> state_seen_;      ///< 1 + newest step of a state that arrived
  std::map<VehicleId, std::uint64_t> state_in_range_;  ///< the same, in range
  std::set<std::pair<VehicleId, RoundKey>> seen_;      ///< consensus packets that arrived in range
  protocol::WriterPin pin_{2};
  protocol::KeyLedger ledger_;
  std::vector<protocol::ConsensusPacket> buffer_;  ///< delivered, not yet used or discarded
  RoundKey key_{};                                 ///< of the current round
  core::TimePoint round_start_{};
  std::int64_t own_write_ns_ = 0;
  std::uint64_t round_timeouts_ = 0;
  std::uint64_t outside_window_ = 0;
  std::uint64_t conflicted_unused_ = 0;
};

}  // namespace swarmtrack::estimation
