#pragma once
/// Average consensus for the distributed WLS of §3.2 (Xiao, Boyd, Lall) and the distributed filter.
///
/// A ConsensusNode is one vehicle's part of one consensus *epoch*: the rounds of one exchange in
/// one time step. Each round it emits one packet and absorbs the packets it heard. Two schemes:
///
/// - kMetropolis: the paper's scheme, x_i <- x_i + sum_j W_ij (x_j - x_i) with Metropolis weights
///   W_ij = 1 / (1 + max(d_i, d_j)). Symmetric weights preserve the network sum only if every link
///   delivers both ways; when i hears j but j misses i, the sum drifts and the fused value is a
///   random point instead of the WLS.
/// - kRatio (default): running-sum ratio consensus (Dominguez-Garcia, Hadjicostis, Vaidya). A node
///   keeps a share y/(1+d) and broadcasts the running sum of what it has given away; receivers take
///   the increment since the last running sum they saw from that sender, so a lost packet only
///   delays mass. The value is the ratio y/w of the numerator and a weight started at 1, and
///   converges to the exact average under independent loss. For WLS the weight cancels
///   (x = P^-1 q), so only the degree a sender divides by matters.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "swarmtrack/protocol/packets.h"

namespace swarmtrack::estimation {

/// A consensus value: dynamic size up to a packet's payload, stored inline (no heap on the hot path).
using ConsensusVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, static_cast<int>(protocol::kMaxConsensusMass), 1>;

enum class ConsensusScheme { kRatio, kMetropolis };
bool ParseConsensusScheme(const std::string& name, ConsensusScheme* scheme);
std::string ToString(ConsensusScheme scheme);

/// Why packets were not used, per node.
struct ConsensusCounters {
  std::uint64_t accepted = 0;
  std::uint64_t other_epoch = 0;  ///< another step/exchange (late, early or replayed)
  std::uint64_t stale_round = 0;  ///< round already absorbed from that sender (duplicate, reordered)
  std::uint64_t malformed = 0;    ///< wrong payload size for this exchange
  std::uint64_t own = 0;          ///< our own packet looped back
};

class ConsensusNode {
 public:
  ConsensusNode(VehicleId self, ConsensusScheme scheme);

  /// Starts an epoch with this node's value. `degree` is the number of neighbours the node believes
  /// hear it this epoch (used to split mass in kRatio and for Metropolis weights).
  void Start(std::uint64_t step, protocol::Exchange exchange, const ConsensusVector& value, std::uint16_t degree);

  /// The packet for the current round (fills step, exchange, round, degree, mass). The header and
  /// sender position are the caller's. Call once per round, before Absorb().
  void Emit(protocol::ConsensusPacket* packet);

  /// Consumes the packets heard in the current round and advances to the next round. Packets of
  /// other epochs, duplicates and malformed ones are ignored and counted. Summation is in sender-id
  /// order, so the result does not depend on arrival order.
  void Absorb(std::span<const protocol::ConsensusPacket> inbox);
  /// The same without copying packets (the simulator hands out pointers into its outbox).
  void Absorb(std::span<const protocol::ConsensusPacket* const> inbox);

  /// Current estimate of the network average of the values started with.
  ConsensusVector Average() const;
  /// Sum of weights mass (kRatio), 1 for kMetropolis; near 0 means the node gave its mass away
  /// and heard nothing back.
  double Weight() const;

  int round() const { return round_; }
  std::uint64_t step() const { return step_; }
  protocol::Exchange exchange() const { return exchange_; }
  int value_size() const { return value_size_; }
  const ConsensusCounters& counters() const { return counters_; }

 private:
  struct PeerRecord {
    VehicleId id = kInvalidVehicle;
    std::uint64_t epoch = 0;  ///< records of an older epoch are reset on first use
    int last_round = -1;
    std::array<double, protocol::kMaxConsensusMass> running_sum{};
  };
  PeerRecord& Peer(VehicleId id);
  VehicleId self_;
  ConsensusScheme scheme_;
  std::uint64_t step_ = 0;
  protocol::Exchange exchange_ = protocol::Exchange::kMeasurementWls;
  int round_ = 0;
  int value_size_ = 0;
  std::uint16_t degree_ = 0;
  bool emitted_ = false;
  ConsensusVector state_;        ///< kRatio: [numerator; weight]; kMetropolis: value
  ConsensusVector kept_;         ///< kRatio: share kept this round
  ConsensusVector running_sum_;  ///< kRatio: total given away this epoch
  ConsensusVector scratch_;
  std::vector<PeerRecord> peers_;
  std::vector<int> peer_slot_;  ///< index into peers_ by vehicle id, -1 if none
  std::uint64_t epoch_ = 0;     ///< counts Start() calls  ///< this epoch's senders; few, so a flat vector beats a map
  std::vector<const protocol::ConsensusPacket*> usable_;  ///< scratch, reused across rounds
  std::vector<const protocol::ConsensusPacket*> pointers_;
  ConsensusCounters counters_;
};

}  // namespace swarmtrack::estimation
